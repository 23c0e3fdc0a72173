// The edge-weights file: magic, version, roadmap digest, target, options, occluders, per-edge
// visibility, FNV-1a checksum of everything before it.

#include "sightline/planning/edge_weights.hpp"

#include <string>

#include "binary_io.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::planning {
namespace {

using detail::Reader;
using detail::Writer;
using Options = MotionVisibilityOptions;

constexpr char kMagic[8] = {'S', 'L', 'W', 'E', 'I', 'G', 'H', 'T'};
// Version 2 has version 1's layout; its weights come from the evaluator of issue 17 (two-sided
// bounds place crossings differently within epsilon / 2). Version-1 files still load, so that a
// cache of them is weighed again (weights_match) rather than refused or reused.
constexpr std::uint32_t kOldestVersion = 1;
constexpr std::uint32_t kVersion = kEdgeWeightsVersion;
constexpr const char* kWhat = "edge weights file";

bool same_mesh(const geometry::TriangleMesh& a, const geometry::TriangleMesh& b) {
  return a.vertices == b.vertices && a.triangles == b.triangles;
}

void write_options(Writer& w, const Options& o) {
  w.pod(static_cast<std::uint8_t>(o.evaluator));
  w.pod(static_cast<std::uint8_t>(o.bound));
  w.pod(static_cast<std::uint8_t>(o.field_of_view));
  w.pod(o.epsilon);
  w.pod(o.merge);
  w.pod(static_cast<std::int32_t>(o.max_depth));
  w.pod(o.arc_accuracy);
  w.pod(o.lambda);
  w.pod(static_cast<std::uint8_t>(o.length));
  w.pod(static_cast<std::uint8_t>(o.temporal));
  w.pod(static_cast<std::uint8_t>(o.hard));
  w.pod(o.prohibitive);
}

template <typename Enum>
Enum read_enum(Reader& r, int count, const std::string& source, const char* field) {
  const auto v = r.pod<std::uint8_t>();
  if (v >= count) throw InputError(source + ": corrupted edge weights file (" + field + ")");
  return static_cast<Enum>(v);
}

Options read_options(Reader& r, const std::string& source) {
  Options o;
  o.evaluator = read_enum<Options::Evaluator>(r, 3, source, "evaluator");
  o.bound = read_enum<Options::Bound>(r, 3, source, "bound");
  o.field_of_view = read_enum<bool>(r, 2, source, "field_of_view");
  o.epsilon = r.pod<double>();
  o.merge = r.pod<double>();
  o.max_depth = r.pod<std::int32_t>();
  o.arc_accuracy = r.pod<double>();
  o.lambda = r.pod<double>();
  o.length = read_enum<Options::LengthMetric>(r, 2, source, "length");
  o.temporal = read_enum<bool>(r, 2, source, "temporal");
  o.hard = read_enum<bool>(r, 2, source, "hard");
  o.prohibitive = r.pod<double>();
  return o;
}

void write_vector(Writer& w, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) w.pod(v[i]);
}

Eigen::Vector3d read_vector(Reader& r) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = r.pod<double>();
  return v;
}

// A point within the workspace bound of the roadmap's coordinates.
Eigen::Vector3d read_point(Reader& r, const std::string& source, const char* field) {
  const Eigen::Vector3d v = read_vector(r);
  if (!(v.cwiseAbs().maxCoeff() <= kRoadmapCoordinateBound)) {
    throw InputError(source + ": corrupted edge weights file (" + field +
                     " not finite or beyond 1e6 m)");
  }
  return v;
}

// A length, penalty or time: never negative or NaN (infinite: an edge no plan may use).
double read_amount(Reader& r, const std::string& source, const char* field) {
  const double v = r.pod<double>();
  if (!(v >= 0.0))
    throw InputError(source + ": corrupted edge weights file (" + field + " negative or NaN)");
  return v;
}

// A count, refused when the rest of the file cannot hold that many items of `size` bytes.
std::uint64_t read_count(Reader& r, std::size_t size, const std::string& source) {
  const auto n = r.pod<std::uint64_t>();
  if (n > r.remaining() / size) throw InputError(source + ": truncated edge weights file");
  return n;
}

void write_motion(Writer& w, const MotionVisibility& m) {
  w.pod(static_cast<std::uint64_t>(m.crossings.size()));
  for (const auto& c : m.crossings) {
    w.pod(c.tau);
    write_vector(w, c.p_W);
    w.pod(static_cast<std::uint8_t>(c.kind));
  }
  w.pod(static_cast<std::uint64_t>(m.segments.size()));
  for (const auto& s : m.segments) {
    w.pod(s.tau_begin);
    w.pod(s.tau_end);
    w.pod(static_cast<std::uint8_t>(s.label));
    w.pod(s.arc_length);
  }
  for (double v : {m.w_occ, m.w_dist, m.weight, m.time_out_of_sight, m.longest_loss, m.sensor_arc})
    w.pod(v);
  for (std::size_t v : {m.distance_evaluations, m.visibility_evaluations, m.frustum_evaluations,
                        m.fk_evaluations}) {
    w.pod(static_cast<std::uint64_t>(v));
  }
}

MotionVisibility read_motion(Reader& r, const std::string& source) {
  MotionVisibility m;
  m.crossings.resize(read_count(r, 33, source));
  for (auto& c : m.crossings) {
    c.tau = r.pod<double>();
    if (!(c.tau >= 0.0 && c.tau <= 1.0))
      throw InputError(source + ": corrupted edge weights file (crossing tau)");
    c.p_W = read_point(r, source, "crossing position");
    c.kind = read_enum<VisibilityCrossing::Kind>(r, 2, source, "crossing kind");
  }
  m.segments.resize(read_count(r, 25, source));
  for (auto& s : m.segments) {
    s.tau_begin = r.pod<double>();
    s.tau_end = r.pod<double>();
    if (!(0.0 <= s.tau_begin && s.tau_begin <= s.tau_end && s.tau_end <= 1.0)) {
      throw InputError(source + ": corrupted edge weights file (segment tau)");
    }
    s.label = read_enum<SegmentLabel>(r, 4, source, "segment label");
    s.arc_length = read_amount(r, source, "segment arc length");
  }
  for (double* v :
       {&m.w_occ, &m.w_dist, &m.weight, &m.time_out_of_sight, &m.longest_loss, &m.sensor_arc}) {
    *v = read_amount(r, source, "edge penalty or length");
  }
  for (std::size_t* v : {&m.distance_evaluations, &m.visibility_evaluations, &m.frustum_evaluations,
                         &m.fk_evaluations}) {
    *v = r.pod<std::uint64_t>();
  }
  return m;
}

}  // namespace

bool same_results(const Options& a, const Options& b) {
  return a.evaluator == b.evaluator && a.bound == b.bound && a.field_of_view == b.field_of_view &&
         a.epsilon == b.epsilon && a.merge == b.merge && a.max_depth == b.max_depth &&
         a.arc_accuracy == b.arc_accuracy && a.lambda == b.lambda && a.length == b.length &&
         a.temporal == b.temporal && a.hard == b.hard && a.prohibitive == b.prohibitive;
}

bool weights_match(const EdgeWeights& weights, const Roadmap& roadmap,
                   const std::vector<geometry::Occluder>& occluders,
                   const Eigen::Vector3d& target_W, const Options& options) {
  if (weights.version != kVersion || weights.roadmap_digest != roadmap_digest(roadmap) ||
      weights.edges.size() != roadmap.edges().size() || weights.target_W != target_W ||
      !same_results(weights.options, options) || weights.occluders.size() != occluders.size()) {
    return false;
  }
  for (std::size_t i = 0; i < occluders.size(); ++i) {
    if (weights.occluders[i].id != occluders[i].id ||
        !same_mesh(weights.occluders[i].mesh, occluders[i].mesh)) {
      return false;
    }
  }
  return true;
}

void save_edge_weights(const std::filesystem::path& path, const EdgeWeights& weights) {
  Writer w;
  for (char c : kMagic) w.pod(c);
  w.pod(kVersion);
  w.pod(weights.roadmap_digest);
  write_vector(w, weights.target_W);
  write_options(w, weights.options);
  w.pod(static_cast<std::uint64_t>(weights.occluders.size()));
  for (const auto& o : weights.occluders) {
    w.text(o.id);
    w.pod(static_cast<std::uint64_t>(o.mesh.vertices.size()));
    for (const auto& v : o.mesh.vertices) write_vector(w, v);
    w.pod(static_cast<std::uint64_t>(o.mesh.triangles.size()));
    for (const auto& t : o.mesh.triangles) {
      for (std::uint32_t i : t) w.pod(i);
    }
  }
  w.pod(static_cast<std::uint64_t>(weights.edges.size()));
  for (const auto& m : weights.edges) write_motion(w, m);
  detail::write_checksummed(path, w.buffer());
}

std::string encode_motions(const std::vector<MotionVisibility>& motions) {
  Writer w;
  w.pod(static_cast<std::uint64_t>(motions.size()));
  for (const auto& m : motions) write_motion(w, m);
  return w.buffer();
}

std::vector<MotionVisibility> decode_motions(std::string_view bytes, const std::string& source) {
  const std::string data(bytes);
  Reader r(data, data.size(), source, "edge visibility message");
  std::vector<MotionVisibility> motions(read_count(r, 96, source));
  for (auto& m : motions) m = read_motion(r, source);
  if (r.remaining() != 0)
    throw InputError(source + ": corrupted edge visibility message (trailing bytes)");
  return motions;
}

EdgeWeights load_edge_weights(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string data = detail::read_checksummed(path, kMagic, kOldestVersion, kVersion, kWhat);
  Reader r(data, data.size(), source, kWhat);
  for (std::size_t i = 0; i < sizeof kMagic; ++i) (void)r.pod<char>();
  EdgeWeights weights;
  weights.version = r.pod<std::uint32_t>();
  weights.roadmap_digest = r.pod<std::uint64_t>();
  weights.target_W = read_point(r, source, "target");
  weights.options = read_options(r, source);
  weights.occluders.resize(read_count(r, 20, source));  // id length, two counts
  for (auto& o : weights.occluders) {
    o.id = r.text();
    o.mesh.vertices.resize(read_count(r, 24, source));
    for (auto& v : o.mesh.vertices) v = read_point(r, source, "occluder vertex");
    o.mesh.triangles.resize(read_count(r, 12, source));
    for (auto& t : o.mesh.triangles) {
      for (auto& i : t) {
        i = r.pod<std::uint32_t>();
        if (i >= o.mesh.vertices.size())
          throw InputError(source + ": corrupted edge weights file (vertex index)");
      }
    }
    // The boundary is rebuilt from these occluders: each needs an id of its own and a surface.
    if (o.id.empty() || o.mesh.triangles.empty()) {
      throw InputError(source + ": corrupted edge weights file (an occluder without " +
                       (o.id.empty() ? "an id)" : "triangles: '" + o.id + "')"));
    }
    for (const auto& other : weights.occluders) {
      if (&other == &o) break;
      if (other.id == o.id)
        throw InputError(source + ": corrupted edge weights file (occluder id '" + o.id +
                         "' twice)");
    }
  }
  weights.edges.resize(read_count(r, 96, source));  // two counts, six doubles, four counters
  for (auto& m : weights.edges) m = read_motion(r, source);
  if (r.remaining() != 0)
    throw InputError(source + ": corrupted edge weights file (trailing bytes)");
  return weights;
}

}  // namespace sightline::planning
