// Fuzzing: the whole pipeline (PLC build, validation, groom, collar, refine, domain, verify) on
// small PLCs decoded from the bytes. The decoding starts from a box of 12 triangles whose 8
// corners the bytes move, coarsely or by tiny amounts (small angles, near-degenerate facets),
// and adds points inside it (point features) and segments between points; it is written as a
// TetGen .poly, so the reader runs too. Each run is bounded: 4000 vertices, 10 s.
// Answers: an InputError or an invalid PLC (the input's fault), a limit reached. Anything else
// is a finding: another exception, a groom verdict that fails, a mesh that `verify` finds not
// Delaunay or not conforming.
#include "fuzz_support.hpp"

#include "pipeline.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace {

// The bytes, read one at a time; 0 once they run out.
class Bytes {
public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  unsigned next() { return at_ < size_ ? data_[at_++] : 0u; }

private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

std::string decode_poly(Bytes& b) {
  const unsigned mode = b.next();
  // How far the corners move: none, a little (small angles), up to half the box.
  const double scale = (mode & 3) == 0 ? 0 : (mode & 3) == 1 ? 1e-3 : (mode & 3) == 2 ? 0.05 : 1;
  std::vector<std::string> points;
  for (int i = 0; i < 8; ++i) {
    double c[3] = {double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)};
    for (double& x : c)
      x = 4 * x + scale * (double(int(b.next() % 17) - 8) / 8.0);
    points.push_back(fmt::format("{} {} {}", c[0], c[1], c[2]));
  }
  const unsigned inner = b.next() % 6;
  for (unsigned i = 0; i < inner; ++i) {
    double c[3];
    for (double& x : c)
      x = 0.5 + 3.0 * double(b.next()) / 255.0;
    points.push_back(fmt::format("{} {} {}", c[0], c[1], c[2]));
  }
  // The box's faces, two triangles each (the diagonal chosen by the bytes).
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<std::string> facets;
  for (const auto& q : quads) {
    if (b.next() & 1) {
      facets.push_back(fmt::format("3 {} {} {}", q[0], q[1], q[2]));
      facets.push_back(fmt::format("3 {} {} {}", q[0], q[2], q[3]));
    } else {
      facets.push_back(fmt::format("3 {} {} {}", q[0], q[1], q[3]));
      facets.push_back(fmt::format("3 {} {} {}", q[1], q[2], q[3]));
    }
  }
  const unsigned segments = b.next() % 3;
  for (unsigned i = 0; i < segments; ++i)
    facets.push_back(fmt::format("2 {} {}", b.next() % points.size(), b.next() % points.size()));
  std::string poly = fmt::format("{} 3 0 0\n", points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    poly += fmt::format("{} {}\n", i, points[i]);
  poly += fmt::format("{} 0\n", facets.size());
  for (const auto& f : facets)
    poly += "1\n" + f + "\n";
  return poly + "0\n0\n";
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace collarmesh;
  Bytes bytes(data, size);
  const std::string poly = decode_poly(bytes);
  cli::MeshOptions options;
  options.groom.inspect.file =
      fuzz::write_input(reinterpret_cast<const std::uint8_t*>(poly.data()), poly.size(), "poly");
  options.groom.max_points = options.refine.max_points = 4000;
  options.verify = true;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  cli::PipelineHooks hooks;
  hooks.cancelled = [&] { return std::chrono::steady_clock::now() > deadline; };
  fuzz::expect_only_input_errors<cli::PlcInvalid, GroomLimitReached, CollarLimitReached,
                                 RefineLimitReached, cli::MeshCancelled>([&] {
    const cli::MeshRun run = cli::run_mesh(options, hooks);
    if (!run.verdict.holds()) {
      std::fprintf(stderr, "fuzz: the mesh fails verify:\n%s\n%s\n", run.verdict.summary().c_str(),
                   poly.c_str());
      std::abort();
    }
  });
  return 0;
}
