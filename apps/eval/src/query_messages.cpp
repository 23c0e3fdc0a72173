// Query records between ranks (query_messages.hpp).

#include "query_messages.hpp"

#include <type_traits>

#include "sightline/distributed/message.hpp"

namespace sightline::apps {
namespace {

using distributed::MessageReader;
using distributed::MessageWriter;

static_assert(std::is_trivially_copyable_v<planning::PathQuality>);

void put_path(MessageWriter& w, const PathRecord& p) {
  w.put(p.status);
  w.put(static_cast<std::uint64_t>(p.nodes.size()));
  for (std::uint32_t v : p.nodes) w.put(v);
  w.put(p.w_occ);
  w.put(p.w_dist);
  w.put(p.psi);
  w.put(static_cast<std::uint64_t>(p.iterations));
  w.put(static_cast<std::uint64_t>(p.evaluated_edges));
  w.put(p.seconds);
  w.put(p.quality);
  w.put(static_cast<std::uint64_t>(p.added_nodes));
}

PathRecord get_path(MessageReader& r) {
  PathRecord p;
  p.status = r.get<planning::PlanStatus>();
  p.nodes.resize(r.get<std::uint64_t>());
  for (auto& v : p.nodes) v = r.get<std::uint32_t>();
  p.w_occ = r.get<double>();
  p.w_dist = r.get<double>();
  p.psi = r.get<double>();
  p.iterations = r.get<std::uint64_t>();
  p.evaluated_edges = r.get<std::uint64_t>();
  p.seconds = r.get<double>();
  p.quality = r.get<planning::PathQuality>();
  p.added_nodes = r.get<std::uint64_t>();
  return p;
}

}  // namespace

std::string encode_queries(const std::vector<std::pair<std::size_t, QueryRecord>>& records) {
  MessageWriter w;
  w.put(static_cast<std::uint64_t>(records.size()));
  for (const auto& [index, q] : records) {
    w.put(static_cast<std::uint64_t>(index));
    w.put(q.start);
    w.put(q.goal);
    put_path(w, q.shortest);
    put_path(w, q.aware);
    w.put(q.constrained.has_value());
    if (q.constrained) put_path(w, *q.constrained);
  }
  return w.bytes();
}

std::vector<std::pair<std::size_t, QueryRecord>> decode_queries(std::string_view bytes) {
  MessageReader r(bytes);
  std::vector<std::pair<std::size_t, QueryRecord>> records(r.get<std::uint64_t>());
  for (auto& [index, q] : records) {
    index = r.get<std::uint64_t>();
    q.start = r.get<std::uint32_t>();
    q.goal = r.get<std::uint32_t>();
    q.shortest = get_path(r);
    q.aware = get_path(r);
    if (r.get<bool>()) q.constrained = get_path(r);
  }
  if (!r.done()) throw std::runtime_error("query records: trailing bytes");
  return records;
}

}  // namespace sightline::apps
