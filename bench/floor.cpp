// Bench: the floor of Delaunay refinement. No refiner that builds a Delaunay tetrahedralization
// can be faster than triangulating its own output points once, in bulk; this times that, with
// CGAL's Delaunay_triangulation_3 and its spatially sorted range insertion, on the points of a
// mesh file (Medit .mesh or TetGen .node/.ele). It reads the file untimed and prints one JSON
// object: points, finite cells, seconds. Used by bench/run; no part of the mesher.
#include "readers.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <exception>
#include <iostream>
#include <vector>

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Delaunay = CGAL::Delaunay_triangulation_3<K, CGAL::Fast_location>;
} // namespace

int main(int argc, char** argv) {
  CLI::App app{"Times CGAL's bulk Delaunay tetrahedralization of a mesh file's points (the "
               "floor of bench/run)"};
  std::string path;
  int repeat = 1;
  app.add_option("MESH", path, "Medit .mesh, or TetGen .node/.ele")->required();
  app.add_option("--repeat", repeat, "Triangulate this many times; the fastest counts")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    const collarmesh::TetMesh mesh = collarmesh::importers::read_tet_mesh(path);
    std::vector<K::Point_3> points;
    points.reserve(mesh.points.size());
    for (const auto& p : mesh.points)
      points.emplace_back(p.x, p.y, p.z);
    double best = 0;
    std::size_t cells = 0;
    for (int i = 0; i < repeat; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      Delaunay dt(points.begin(), points.end());
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (i == 0 || s < best) best = s;
      cells = dt.number_of_finite_cells();
    }
    std::cout << nlohmann::json{{"mesh", path},
                                {"points", points.size()},
                                {"finite_cells", cells},
                                {"seconds", best}}
              << "\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "collarmesh_floor: %s\n", e.what());
    return 1;
  }
  return 0;
}
