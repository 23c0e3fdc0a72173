#include "sightline/eval/statistics.hpp"

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <stdexcept>

namespace sightline::apps {

Summary summarise(const std::vector<double>& values) {
  Summary s;
  s.n = values.size();
  if (s.n == 0) return s;
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(s.n);
  if (s.n < 2) return s;
  double squares = 0.0;
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(squares / static_cast<double>(s.n - 1));
  return s;
}

PairedTTest paired_t_test(const std::vector<double>& first, const std::vector<double>& second) {
  if (first.size() != second.size())
    throw std::invalid_argument("paired_t_test: samples of different sizes");
  std::vector<double> d(first.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = first[i] - second[i];
  PairedTTest r;
  r.n = d.size();
  r.difference = summarise(d);
  if (r.n < 2 || !(r.difference.sd > 0.0)) return r;
  r.defined = true;
  r.df = static_cast<double>(r.n - 1);
  const boost::math::students_t_distribution<double> dist(r.df);
  const double se = r.difference.sd / std::sqrt(static_cast<double>(r.n));
  r.t = r.difference.mean / se;
  r.t_crit_one_sided = boost::math::quantile(dist, 0.95);
  r.t_crit_two_sided = boost::math::quantile(dist, 0.975);
  r.p_one_sided = boost::math::cdf(boost::math::complement(dist, r.t));
  r.p_two_sided = 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(r.t)));
  r.ci95 = r.t_crit_two_sided * se;
  return r;
}

}  // namespace sightline::apps
