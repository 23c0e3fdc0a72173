#pragma once
// Member-by-member and element-by-element comparisons, for the read/write identity and
// determinism tests.

#include <gtest/gtest.h>

#include <cstddef>
#include <string>

namespace sightline::test {

/// EXPECT_EQ on each listed member of `a` and `b`; a failure names the member by its place in
/// the list (0 for the first).
template <class T, class... Members>
void expect_fields_eq(const T& a, const T& b, Members T::*... fields) {
  std::size_t place = 0;
  (
      [&] {
        EXPECT_EQ(a.*fields, b.*fields) << "member " << place << " of the list";
        ++place;
      }(),
      ...);
}

/// Equal sizes, then `expect(a[i], b[i])` for each element, under a trace naming `i`.
template <class Sequence, class Expect>
void expect_each(const Sequence& a, const Sequence& b, Expect expect) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("element " + std::to_string(i));
    expect(a[i], b[i]);
  }
}

}  // namespace sightline::test
