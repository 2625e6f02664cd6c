// Exporters: shared pieces of the text writers (see text_file.hpp).
#include "text_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

namespace collarmesh::exporters {

std::string region_name(std::int32_t region) {
  return fmt::format("Region{}", region);
}

std::string marker_name(const TetMesh& mesh, std::int32_t marker) {
  const auto it = mesh.marker_names.find(marker);
  return it != mesh.marker_names.end() ? it->second : fmt::format("Marker{}", marker);
}

Groups tets_by_region(const TetMesh& m) {
  Groups g;
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    g[m.tet_region.empty() ? 0 : m.tet_region[t]].push_back(t);
  return g;
}

Groups triangles_by_marker(const TetMesh& m) {
  Groups g;
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    g[m.triangle_marker.empty() ? 0 : m.triangle_marker[t]].push_back(t);
  return g;
}

std::vector<std::array<std::int64_t, 2>> triangle_tets(const TetMesh& m) {
  struct Hash {
    std::size_t operator()(const std::array<std::uint32_t, 3>& k) const {
      std::uint64_t h = k[0];
      h = h * 0x9E3779B97F4A7C15ull ^ k[1];
      h = h * 0x9E3779B97F4A7C15ull ^ k[2];
      return std::size_t(h ^ (h >> 29));
    }
  };
  std::unordered_map<std::array<std::uint32_t, 3>, std::size_t, Hash> index;
  index.reserve(m.triangles.size());
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    auto k = m.triangles[i];
    std::sort(k.begin(), k.end());
    index.emplace(k, i);
  }
  std::vector<std::array<std::int64_t, 2>> out(m.triangles.size(), {-1, -1});
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    for (int off = 0; off < 4; ++off) {
      std::array<std::uint32_t, 3> k{};
      for (int j = 0, n = 0; j < 4; ++j)
        if (j != off) k[std::size_t(n++)] = m.tets[t][std::size_t(j)];
      std::sort(k.begin(), k.end());
      const auto it = index.find(k);
      if (it != index.end() && out[it->second][0] < 0) out[it->second] = {std::int64_t(t), off};
    }
  return out;
}

} // namespace collarmesh::exporters
