// Parameter sweeps of sightline eval (sweep.hpp).

#include "sightline/eval/sweep.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <set>

#include "sightline/geometry/error.hpp"

namespace sightline::apps {
namespace {

// The shortest text that reads back as v.
std::string shortest(double v) {
  char text[32];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, v);
  return ec == std::errc() ? std::string(text, end) : std::to_string(v);
}

void check_value(SweepParameter p, double v, std::string_view option) {
  const bool ok = std::isfinite(v) && (p == SweepParameter::lambda    ? v >= 0.0 && v < 1.0
                                       : p == SweepParameter::psi_max ? v >= 0.0
                                                                      : v > 0.0);
  if (!ok) {
    const char* range = p == SweepParameter::lambda    ? "in [0, 1)"
                        : p == SweepParameter::psi_max ? ">= 0"
                                                       : "> 0";
    throw InputError(std::string(option) + ": " + enum_name(p) + " " + shortest(v) + " is not " +
                     range);
  }
}

std::string number_or_empty(bool defined, double v) { return defined ? shortest(v) : ""; }

// Four significant digits, for the markdown table (the CSV has every digit).
std::string brief(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

}  // namespace

std::string SweepPoint::folder() const {
  std::string name;
  for (const auto& [p, v] : values) {
    if (!name.empty()) name += '_';
    name += std::string(enum_name(p)) + "-" + shortest(v);
  }
  return name.empty() ? "default" : name;
}

SweepAxis parse_sweep_axis(std::string_view text, std::string_view option) {
  const auto eq = text.find('=');
  const std::string prefix = std::string(option) + " '" + std::string(text) + "'";
  if (eq == std::string_view::npos)
    throw InputError(prefix + ": expected NAME=V1,V2,... (NAME: lambda, epsilon, merge, psi_max)");
  SweepAxis axis;
  const std::string_view name = text.substr(0, eq);
  bool known = false;
  for (const auto& [p, n] : kSweepParameterNames) {
    if (name == n) {
      axis.parameter = p;
      known = true;
    }
  }
  if (!known) throw InputError(prefix + ": unknown parameter (lambda, epsilon, merge or psi_max)");
  std::string_view rest = text.substr(eq + 1);
  while (true) {
    const auto comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size())
      throw InputError(prefix + ": '" + std::string(item) + "' is not a number");
    check_value(axis.parameter, v, option);
    axis.values.push_back(v);
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  return axis;
}

std::vector<SweepPoint> sweep_points(const std::vector<SweepAxis>& axes) {
  std::set<SweepParameter> seen;
  for (const auto& a : axes) {
    if (!seen.insert(a.parameter).second)
      throw InputError(std::string("--sweep: ") + enum_name(a.parameter) + " given twice");
  }
  std::vector<SweepPoint> points{SweepPoint{}};
  for (const auto& a : axes) {
    std::vector<SweepPoint> next;
    for (const auto& p : points) {
      for (double v : a.values) {
        SweepPoint q = p;
        q.values.emplace_back(a.parameter, v);
        next.push_back(std::move(q));
      }
    }
    points = std::move(next);
  }
  return points;
}

Experiment with_values(Experiment x, const SweepPoint& point) {
  for (const auto& [p, v] : point.values) {
    switch (p) {
      case SweepParameter::lambda:
        x.visibility.lambda = v;
        break;
      case SweepParameter::epsilon:
        x.visibility.epsilon = v;
        break;
      case SweepParameter::merge:
        x.visibility.merge = v;
        break;
      case SweepParameter::psi_max:
        x.psi_max = v;
        break;
    }
  }
  return x;
}

void write_sweep_table(const std::filesystem::path& dir, const std::vector<SweepRow>& rows,
                       OutputTransaction& outputs) {
  std::vector<SweepParameter> columns;
  if (!rows.empty()) {
    for (const auto& [p, v] : rows.front().point.values) columns.push_back(p);
  }
  outputs.write(dir / "sweep.md", [&](std::ostream& out) {
    out << "# Parameter sweep\n\nOne evaluation per row (its report in the folder named); "
           "penalties [m] are means over the trial's tested queries, lengths joint-space [rad]; "
           "t and p of the paired t-test (shortest - visibility-aware penalty).\n\n| Experiment";
    for (auto p : columns) out << " | " << enum_name(p);
    out << " | Trial | Queries | Tested | Penalty, aware | Penalty, shortest | Length, aware | "
           "Length, shortest | t | p, one-sided | Report |\n|---";
    for (std::size_t i = 0; i < columns.size() + 10; ++i) out << "|---";
    out << "|\n";
    for (const auto& row : rows) {
      for (const auto& t : row.result.trials) {
        out << "| " << row.experiment;
        for (const auto& [p, v] : row.point.values) out << " | " << shortest(v);
        out << " | " << t.name << " | " << t.queries.size() << " | " << t.tested << " | "
            << brief(t.aware_penalty.mean) << " | " << brief(t.shortest_penalty.mean) << " | "
            << brief(t.aware_length.mean) << " | " << brief(t.shortest_length.mean) << " | "
            << (t.test.defined ? brief(t.test.t) : "") << " | "
            << (t.test.defined ? brief(t.test.p_one_sided) : "") << " | "
            << (row.folder / "report.md").generic_string() << " |\n";
      }
    }
  });
  outputs.write(dir / "sweep.csv", [&](std::ostream& out) {
    out << "experiment";
    for (auto p : columns) out << ',' << enum_name(p);
    out << ",trial,queries,tested,aware_penalty,shortest_penalty,aware_length,shortest_length,t,"
           "p_one_sided,report\n";
    for (const auto& row : rows) {
      for (const auto& t : row.result.trials) {
        out << row.experiment;
        for (const auto& [p, v] : row.point.values) out << ',' << shortest(v);
        out << ",\"" << t.name << "\"," << t.queries.size() << ',' << t.tested << ','
            << shortest(t.aware_penalty.mean) << ',' << shortest(t.shortest_penalty.mean) << ','
            << shortest(t.aware_length.mean) << ',' << shortest(t.shortest_length.mean) << ','
            << number_or_empty(t.test.defined, t.test.t) << ','
            << number_or_empty(t.test.defined, t.test.p_one_sided) << ','
            << (row.folder / "report.md").generic_string() << '\n';
      }
    }
  });
}

}  // namespace sightline::apps
