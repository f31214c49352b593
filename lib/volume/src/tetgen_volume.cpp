#include "fruitmesh/volume/tetgen_volume.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <tetgen.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "face_cleanup.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/statistics.hpp"
#include "fruitmesh/volume/mesh_repair.hpp"

namespace fruitmesh {
namespace {

// p: the surface as a PLC, z: indices from 0, Q: print nothing, M: keep nearly coplanar facets
// apart, A: number the regions the facets bound (solid_tetrahedra), n: each tetrahedron's
// neighbours.
constexpr const char* kFixedSwitches = "pzQMAn";
// The longest time limit accepted (11.6 days): the deadline is kept on the steady clock, whose
// range a limit of 1e300 s would overflow.
constexpr double kMaxTimeLimitS = 1e6;
constexpr const char* kAllowedSwitchChars = "qaYOSTM0123456789./e-";

/// TetGen's terminatetetgen() codes (tetgen.h 1.5, "Terminate TetGen with a given exit code").
std::string tetgen_failure(int code) {
  switch (code) {
    case 1:
      return "TetGen ran out of memory";
    case 2:
      return "TetGen hit an internal error";
    case 3:
      return "TetGen found self-intersecting facets";
    case 4:
      return "TetGen found a feature below its tolerance (very small input feature size)";
    case 5:
      return "TetGen found two nearly coincident facets";
    case 10:
      return "TetGen refused the input (for example duplicated or degenerate facets)";
    default:
      return "TetGen failed with code " + std::to_string(code);
  }
}

// libtet 1.5.0 can end the process on surfaces it should accept: an assertion in its cavity
// filling (tetgen.cxx:16432, fillcavity) fires on some closed, self-intersection-free convex
// hulls of fruit scans, and when it gives up it frees its pools twice. So TetGen runs in a
// child process that sends its result back through a pipe: a child that dies is a surface
// TetGen could not take, reported as such, never a crashed fruitmesh. The child's stderr goes
// to /dev/null, where the assertion's message belongs.

// What the child sends, in this order: the header, then, when the tetrahedra are kept, the
// nodes (3 doubles each) and the tetrahedra (4 uint32 each).
struct ChildHeader {
  std::int32_t status = 0;  // 0: done; a TetGen code (tetgen_failure); kNoTetrahedra
  std::uint64_t nodes = 0, tets = 0, steiner_points = 0;
  double volume_m3 = 0;
  std::uint64_t kept_nodes = 0, kept_tets = 0;
};
constexpr std::int32_t kNoTetrahedra = -1;

bool write_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// TetGen fills every bounded region of the surface, a cavity inside a shell as well as the solid
// around it. A point is inside the solid when a path from it to the outside crosses the surface
// an odd number of times (the parity rule, which the rays figure follows too): each region
// (-A numbers them; facets separate them) gets its depth, 1 next to the outside (a face without
// a neighbour) and one more across each facet inward, and the solid is the regions at an odd
// depth. Exact on the tetrahedra's adjacency alone: no point is located.
std::vector<bool> solid_tetrahedra(const tetgenio& out) {
  const int count = out.numberoftetrahedra;
  const int attributes = out.numberoftetrahedronattributes;
  // The region number is the last attribute; numbered densely here.
  std::vector<std::size_t> region(static_cast<std::size_t>(count));
  std::unordered_map<long long, std::size_t> dense;
  for (int t = 0; t < count; ++t) {
    const auto number = static_cast<long long>(
        out.tetrahedronattributelist[static_cast<std::ptrdiff_t>(t) * attributes + attributes - 1]);
    region[t] = dense.try_emplace(number, dense.size()).first->second;
  }
  std::vector<std::vector<std::size_t>> next_to(dense.size());
  std::vector<std::size_t> depth(dense.size(), 0);  // 0: not reached
  std::vector<std::size_t> queue;
  for (int t = 0; t < count; ++t) {
    for (int k = 0; k < 4; ++k) {
      const int u = out.neighborlist[4 * static_cast<std::ptrdiff_t>(t) + k];
      if (u < 0) {
        if (depth[region[t]] == 0) {
          depth[region[t]] = 1;
          queue.push_back(region[t]);
        }
      } else if (region[u] != region[t]) {
        next_to[region[t]].push_back(region[u]);
      }
    }
  }
  for (std::size_t i = 0; i < queue.size(); ++i) {
    for (const std::size_t r : next_to[queue[i]]) {
      if (depth[r] == 0) {
        depth[r] = depth[queue[i]] + 1;
        queue.push_back(r);
      }
    }
  }
  std::vector<bool> solid(static_cast<std::size_t>(count));
  for (int t = 0; t < count; ++t) solid[t] = depth[region[t]] % 2 == 1;
  return solid;
}

// TetGen on the prepared surface with the parent's parsed switches, in the child: the result
// goes to `fd`.
void tetrahedralize_into(int fd, const std::vector<Vec3>& used, const std::vector<Triangle>& faces,
                         const std::vector<int>& index, tetgenbehavior& behavior,
                         const TetgenParams& params) {
  ChildHeader header;
  tetgenio in;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(used.size());
  in.pointlist = new REAL[3 * used.size()];
  for (std::size_t i = 0; i < used.size(); ++i) {
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + k] = used[i][k];
  }
  in.numberoffacets = static_cast<int>(faces.size());
  in.facetlist = new tetgenio::facet[faces.size()];
  for (std::size_t i = 0; i < faces.size(); ++i) {
    tetgenio::facet& facet = in.facetlist[i];
    tetgenio::init(&facet);
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(facet.polygonlist);
    facet.polygonlist[0].numberofvertices = 3;
    facet.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) facet.polygonlist[0].vertexlist[k] = index[faces[i][k]];
  }
  tetgenio out;
  try {
    tetrahedralize(&behavior, &in, &out);
  } catch (const int code) {
    header.status = code;
    write_all(fd, &header, sizeof header);
    return;
  }
  if (out.numberoftetrahedra <= 0 || out.numberofcorners < 4) {
    header.status = kNoTetrahedra;
    write_all(fd, &header, sizeof header);
    return;
  }
  header.nodes = static_cast<std::uint64_t>(out.numberofpoints);
  header.steiner_points = header.nodes > used.size() ? header.nodes - used.size() : 0;
  auto node = [&out](int i) {
    return Vec3(out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]);
  };
  const std::vector<bool> solid = solid_tetrahedra(out);
  CompensatedSum sum;
  std::vector<Tetrahedron> tets;
  if (params.keep_tets) tets.reserve(static_cast<std::size_t>(out.numberoftetrahedra));
  const int corners = out.numberofcorners;
  for (int t = 0; t < out.numberoftetrahedra; ++t) {
    if (!solid[t]) continue;
    ++header.tets;
    const int* c = out.tetrahedronlist + static_cast<std::ptrdiff_t>(corners) * t;
    const Vec3 o = node(c[0]);
    const double det = (node(c[1]) - o).dot((node(c[2]) - o).cross(node(c[3]) - o));
    sum.add(std::abs(det));
    if (params.keep_tets) {
      Tetrahedron tet{static_cast<std::uint32_t>(c[0]), static_cast<std::uint32_t>(c[1]),
                      static_cast<std::uint32_t>(c[2]), static_cast<std::uint32_t>(c[3])};
      if (det < 0) std::swap(tet[2], tet[3]);
      tets.push_back(tet);
    }
  }
  header.volume_m3 = sum.value() / 6.0;
  if (params.keep_tets) {
    header.kept_nodes = header.nodes;
    header.kept_tets = header.tets;
  }
  if (!write_all(fd, &header, sizeof header)) return;
  if (params.keep_tets) {
    write_all(fd, out.pointlist, sizeof(REAL) * 3 * header.nodes) &&
        write_all(fd, tets.data(), sizeof(Tetrahedron) * tets.size());
  }
}

// A forked child that is killed and reaped unless it was reaped already: an exception between
// fork and waitpid leaves no process behind.
class ChildProcess {
 public:
  explicit ChildProcess(pid_t pid) : pid_(pid) {}
  ~ChildProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      wait();
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  void kill() const { ::kill(pid_, SIGKILL); }
  int wait() {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    return status;
  }

 private:
  pid_t pid_;
};

// One TetGen child at a time: a child forked by another thread while this one's pipe is open
// would inherit its write end, and this read would wait for that child too.
std::mutex g_tetgen_mutex;

// Runs tetrahedralize_into in a child process and reads what it sends.
TetgenResult run_isolated(const std::vector<Vec3>& used, const std::vector<Triangle>& faces,
                          const std::vector<int>& index, tetgenbehavior& behavior,
                          const TetgenParams& params) {
  const std::lock_guard<std::mutex> one_at_a_time(g_tetgen_mutex);
  std::fflush(nullptr);  // the child must not inherit unwritten output and write it again
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) {
    throw Error(std::string("cannot start TetGen: ") + std::strerror(errno));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int error = errno;
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    throw Error(std::string("cannot start TetGen: ") + std::strerror(error));
  }
  if (pid == 0) {
    ::close(pipe_fds[0]);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, STDOUT_FILENO);
      ::dup2(null, STDERR_FILENO);
    }
    int code = 0;
    try {
      tetrahedralize_into(pipe_fds[1], used, faces, index, behavior, params);
    } catch (...) {  // out of memory: no result is sent, which the parent reports
      code = 1;
    }
    ::_exit(code);  // no destructors, no atexit handlers, no unwinding into the caller
  }
  ChildProcess child(pid);
  ::close(pipe_fds[1]);
  // Read until the child closes its end, or kill it at the time limit.
  std::string bytes;
  char buffer[1 << 16];
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(params.time_limit_s);
  bool timed_out = false;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd ready{pipe_fds[0], POLLIN, 0};
    const int polled = ::poll(&ready, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (polled < 0 && errno == EINTR) continue;
    if (polled <= 0) continue;  // not yet: look at the clock again
    const ssize_t n = ::read(pipe_fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    bytes.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(pipe_fds[0]);
  if (timed_out) child.kill();
  const int status = child.wait();
  if (timed_out) {
    std::ostringstream limit;
    limit << params.time_limit_s;
    throw Error("TetGen did not finish within " + limit.str() +
                " s (libtet 1.5.0 can loop on surfaces with many coplanar facets)");
  }
  ChildHeader header;
  if (bytes.size() < sizeof header) {
    if (WIFSIGNALED(status)) {
      throw Error("TetGen aborted on this surface (signal " + std::to_string(WTERMSIG(status)) +
                  ", an internal check of libtet 1.5.0)");
    }
    throw Error("TetGen ended without a result (out of memory?)");
  }
  std::memcpy(&header, bytes.data(), sizeof header);
  if (header.status == kNoTetrahedra) throw Error("TetGen produced no tetrahedra");
  if (header.status != 0) throw Error(tetgen_failure(header.status));
  const std::size_t expected = sizeof header + sizeof(double) * 3 * header.kept_nodes +
                               sizeof(Tetrahedron) * header.kept_tets;
  if (bytes.size() != expected) throw Error("TetGen's result came back incomplete");
  TetgenResult result;
  result.nodes = header.nodes;
  result.tets = header.tets;
  result.steiner_points = header.steiner_points;
  result.volume_m3 = header.volume_m3;
  const char* at = bytes.data() + sizeof header;
  result.mesh.nodes.resize(header.kept_nodes);
  for (Vec3& p : result.mesh.nodes) {
    double xyz[3];
    std::memcpy(xyz, at, sizeof xyz);
    at += sizeof xyz;
    p = Vec3(xyz[0], xyz[1], xyz[2]);
  }
  result.mesh.tets.resize(header.kept_tets);
  if (header.kept_tets > 0)
    std::memcpy(result.mesh.tets.data(), at, sizeof(Tetrahedron) * header.kept_tets);
  return result;
}

}  // namespace

TetgenResult tetgen_volume(const Mesh& mesh, const TetgenParams& params) {
  const MeshTopology topology = analyze_topology(mesh);
  if (!topology.closed) {
    throw Error("TetGen needs a closed surface (" + std::to_string(topology.boundary_edges) +
                " boundary edges)");
  }
  if (!(params.time_limit_s > 0) || !(params.time_limit_s <= kMaxTimeLimitS)) {
    throw Error("TetGen's time limit must be a positive number of seconds, at most 1e6");
  }
  if (params.quality_switches.find_first_not_of(kAllowedSwitchChars) != std::string::npos) {
    throw Error("TetGen switches '" + params.quality_switches +
                "': only q, a, Y, O, S, T, M and numbers are accepted");
  }

  // Vertices at one position are one point (TetGen would merge them too); the faces that then
  // bound nothing (degenerate faces, opposite pairs) go, which changes no volume and spares
  // TetGen its "duplicated facets" refusal.
  const WeldResult welded = weld_coincident_vertices(mesh);
  std::vector<Triangle> faces = detail::clean_faces(welded.mesh.faces, true).faces;
  if (faces.empty()) throw Error("TetGen input: no face is left after welding");
  // libtet 1.5.0 frees its memory pools twice when it gives up (terminatetetgen() frees them,
  // then ~tetgenmesh() does again during unwinding), so its refusal of a self-intersecting
  // surface would end the child without a reason: that case is caught before TetGen runs.
  Mesh clean{welded.mesh.vertices, faces};
  if (self_intersects(clean)) {
    throw Error("TetGen needs a surface free of self-intersections (this one has some)");
  }

  // Only referenced vertices go in: a loose vertex inside would become a Steiner point.
  std::vector<int> index(clean.vertices.size(), -1);
  std::vector<Vec3> used;
  for (const Triangle& t : clean.faces) {
    for (const std::uint32_t v : t) {
      if (index[v] < 0) {
        index[v] = static_cast<int>(used.size());
        used.push_back(clean.vertices[v]);
      }
    }
  }

  std::string switches = kFixedSwitches + params.quality_switches;
  tetgenbehavior behavior;
  if (!behavior.parse_commandline(switches.data())) {
    throw Error("TetGen switches '" + params.quality_switches + "' are not valid");
  }
  return run_isolated(used, clean.faces, index, behavior, params);
}

std::string format_tets_medit(const TetMesh& tets) {
  std::ostringstream out;
  out.precision(17);
  out << "MeshVersionFormatted 2\nDimension 3\nVertices\n" << tets.nodes.size() << "\n";
  for (const Vec3& p : tets.nodes) out << p.x() << ' ' << p.y() << ' ' << p.z() << " 0\n";
  out << "Tetrahedra\n" << tets.tets.size() << "\n";
  for (const Tetrahedron& t : tets.tets) {
    out << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << ' ' << t[3] + 1 << " 0\n";
  }
  out << "End\n";
  return out.str();
}

std::string format_tets_vtk(const TetMesh& tets) {
  std::ostringstream out;
  out.precision(17);
  out << "# vtk DataFile Version 3.0\nfruitmesh tetrahedra\nASCII\nDATASET UNSTRUCTURED_GRID\n"
      << "POINTS " << tets.nodes.size() << " double\n";
  for (const Vec3& p : tets.nodes) out << p.x() << ' ' << p.y() << ' ' << p.z() << "\n";
  out << "CELLS " << tets.tets.size() << ' ' << 5 * tets.tets.size() << "\n";
  for (const Tetrahedron& t : tets.tets) {
    out << "4 " << t[0] << ' ' << t[1] << ' ' << t[2] << ' ' << t[3] << "\n";
  }
  out << "CELL_TYPES " << tets.tets.size() << "\n";
  for (std::size_t i = 0; i < tets.tets.size(); ++i) out << "10\n";
  return out.str();
}

void write_tets(const std::filesystem::path& path, const TetMesh& tets) {
  const std::string ext = lowercase_extension(path);
  if (ext == "mesh") {
    write_file_atomically(path, format_tets_medit(tets));
  } else if (ext == "vtk") {
    write_file_atomically(path, format_tets_vtk(tets));
  } else {
    throw_file_error(path, "tetrahedra are written as .mesh (MEDIT) or .vtk (legacy VTK)");
  }
}

}  // namespace fruitmesh
