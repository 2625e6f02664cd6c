cmake_minimum_required(VERSION 3.22)
project(collarmesh VERSION 0.1.0 LANGUAGES CXX)

# collarmesh: conforming Delaunay tetrahedral meshing after "Robust three dimensional Delaunay
# refinement". Every dependency comes from Debian's packages; nothing is downloaded at build time.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(COLLARMESH_BUILD_TESTS "Build the test suite" ON)
# Sanitized builds (issue 7): ASan and UBSan on everything, for the test suite (.ci/run's
# sanitized pass); the fuzz targets of fuzz/ need clang and add libFuzzer's coverage.
option(COLLARMESH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(COLLARMESH_FUZZ "Build the libFuzzer targets of fuzz/ (clang; implies the sanitizers)" OFF)

add_compile_options(-Wall -Wextra)
if(COLLARMESH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "COLLARMESH_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  set(COLLARMESH_SANITIZE ON)
endif()
if(COLLARMESH_SANITIZE)
  # Clang, for its ignorelist: UBSan findings in the libraries' code (tests/sanitizer/) are
  # theirs; everywhere else UB aborts (no recovery), so that a test or a fuzz run fails on it.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "COLLARMESH_SANITIZE needs clang (its sanitizer ignorelist): "
                        "-DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fsanitize-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/tests/sanitizer/ignorelist.txt
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# CGAL: exact predicates, 2D/3D triangulations, AABB trees, box intersection.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL REQUIRED)
# OpenMesh: its config, not CGAL's FindOpenMesh module (which fails here).
find_package(OpenMesh CONFIG REQUIRED)
# OpenCASCADE: STEP/IGES/BREP and BRepMesh.
find_package(OpenCASCADE REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# pybind11, for the Python module the FreeCAD workbench uses, built for the interpreter FreeCAD
# embeds (/usr/bin/python3): found here so that a missing package is reported at configure time.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python that FreeCAD embeds")
find_package(Python3 COMPONENTS Interpreter Development)
find_package(pybind11 CONFIG)

# --- public types ----------------------------------------------------------------------------
add_library(collarmesh_core STATIC engine/core/names.cpp)
target_include_directories(collarmesh_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/engine/include)

# --- importers: one library per dependency, so that a reader's heavy headers stay in it ------
add_library(collarmesh_read_text STATIC importers/tetgen_reader.cpp importers/medit_reader.cpp
                                        importers/text_scanner.cpp)
target_include_directories(collarmesh_read_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/importers)
target_link_libraries(collarmesh_read_text PUBLIC collarmesh_core PRIVATE fmt::fmt)

add_library(collarmesh_read_surface STATIC importers/surface_mesh_reader.cpp)
target_include_directories(collarmesh_read_surface PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/importers)
target_link_libraries(collarmesh_read_surface PUBLIC collarmesh_core PRIVATE OpenMeshCore fmt::fmt)

# Planar facets made flat: shared by the CAD reader and the PLC build.
add_library(collarmesh_plane_snap STATIC importers/plane_snap.cpp)
target_include_directories(collarmesh_plane_snap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/importers)
target_link_libraries(collarmesh_plane_snap PUBLIC collarmesh_core)

# Planar facets triangulated in their planes (CGAL's 2D constrained Delaunay): the PLC build's
# validation and the CAD reader's planar faces beside faces cut in strips.
add_library(collarmesh_facet_triangulation STATIC importers/facet_triangulation.cpp
                                                  importers/describe.cpp)
target_include_directories(collarmesh_facet_triangulation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/importers)
target_link_libraries(collarmesh_facet_triangulation PUBLIC collarmesh_core PRIVATE CGAL::CGAL fmt::fmt
                                                                           Eigen3::Eigen)

add_library(collarmesh_read_cad STATIC importers/cad_reader.cpp importers/ruled_strips.cpp
                                      importers/brep_surfaces.cpp)
target_include_directories(collarmesh_read_cad PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/importers)
target_include_directories(collarmesh_read_cad SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
target_link_libraries(collarmesh_read_cad PUBLIC collarmesh_core collarmesh_plane_snap
  PRIVATE collarmesh_facet_triangulation fmt::fmt nlohmann_json::nlohmann_json
          TKernel TKMath TKG3d TKBRep TKGeomBase TKGeomAlgo TKTopAlgo TKMesh TKShHealing TKBO
          TKXSBase TKSTEP TKIGES)

# plc_builder, validation and angle measurement: the CGAL-heavy part of the import stage.
add_library(collarmesh_importers STATIC importers/read_any.cpp importers/plc_builder.cpp
                                        importers/validate.cpp
                                        importers/angles.cpp)
target_include_directories(collarmesh_importers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/importers)
target_link_libraries(collarmesh_importers
  PUBLIC collarmesh_core collarmesh_read_text collarmesh_read_surface collarmesh_read_cad
         collarmesh_plane_snap collarmesh_facet_triangulation
  PRIVATE CGAL::CGAL fmt::fmt)

# --- engine/delaunay: the live Delaunay tetrahedralization, the one user of CGAL's Triangulation_3
add_library(collarmesh_delaunay STATIC engine/delaunay/delaunay.cpp engine/delaunay/circumsphere.cpp)
target_include_directories(collarmesh_delaunay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/engine/include)
target_link_libraries(collarmesh_delaunay PUBLIC collarmesh_core PRIVATE CGAL::CGAL)

# --- groom stage (engine/groom): Theorem 4.2 ------------------------------------------------
add_library(collarmesh_groom STATIC engine/groom/parameters.cpp engine/groom/groom.cpp
                                    engine/verify/groom_check.cpp engine/verify/mesh_check.cpp
                                    engine/verify/collar_region.cpp)
target_include_directories(collarmesh_groom PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/engine/include)
target_link_libraries(collarmesh_groom PUBLIC collarmesh_core collarmesh_delaunay PRIVATE fmt::fmt)

# --- exporters -------------------------------------------------------------------------------
# Collar stage (seed 4.2-4.3): arcs on the groomed PLC.
add_library(collarmesh_collar STATIC engine/collar/collar.cpp)
target_include_directories(collarmesh_collar PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/engine/include)
target_link_libraries(collarmesh_collar PUBLIC collarmesh_groom PRIVATE CGAL::CGAL)

# Domain stage: regions of a conforming tetrahedralization.
add_library(collarmesh_domain STATIC engine/domain/domain.cpp)
target_include_directories(collarmesh_domain PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/engine/include)
target_link_libraries(collarmesh_domain PUBLIC collarmesh_delaunay PRIVATE CGAL::CGAL)

# Refine stage: encroachment, lenses and the refinement loop.
add_library(collarmesh_refine STATIC engine/refine/encroach.cpp engine/refine/refine.cpp)
target_include_directories(collarmesh_refine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/engine/include)
target_link_libraries(collarmesh_refine PUBLIC collarmesh_collar collarmesh_domain PRIVATE CGAL::CGAL)

add_library(collarmesh_exporters STATIC exporters/poly_writer.cpp exporters/vtu_writer.cpp
                                       exporters/tet_mesh_writer.cpp exporters/text_file.cpp
                                       exporters/output_files.cpp
                                       exporters/second_order.cpp exporters/gmsh_writer.cpp
                                       exporters/abaqus_writer.cpp)
target_include_directories(collarmesh_exporters PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/exporters)
target_link_libraries(collarmesh_exporters PUBLIC collarmesh_core PRIVATE fmt::fmt)

# --- the command line ------------------------------------------------------------------------
# The pipeline behind the subcommands (inspect, groom, verify, mesh as one call), which the
# Python module runs too.
add_library(collarmesh_pipeline STATIC cli/inspect.cpp cli/report_json.cpp cli/report_text.cpp
                                       cli/groom.cpp cli/verify.cpp cli/pipeline.cpp)
target_include_directories(collarmesh_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(collarmesh_pipeline PUBLIC collarmesh_importers collarmesh_exporters
                                                 collarmesh_refine nlohmann_json::nlohmann_json
                                          PRIVATE fmt::fmt)
add_executable(collarmesh cli/main.cpp cli/mesh.cpp cli/interrupt.cpp)
target_link_libraries(collarmesh PRIVATE collarmesh_pipeline CLI11::CLI11 fmt::fmt)
install(TARGETS collarmesh RUNTIME DESTINATION bin)

# --- python/: the module `collarmesh` for /usr/bin/python3 (FreeCAD's interpreter) -----------
if(COLLARMESH_SANITIZE)
  # A sanitized extension module cannot load into the interpreter, which is not: the sanitized
  # build leaves out the module, and with it the Python and FreeCAD tests.
  message(STATUS "COLLARMESH_SANITIZE: the Python module and its tests are not built")
elseif(pybind11_FOUND AND Python3_Development_FOUND)
  pybind11_add_module(collarmesh_python NO_EXTRAS python/collarmesh_module.cpp)
  set_target_properties(collarmesh_python PROPERTIES OUTPUT_NAME collarmesh
                                                     LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  target_compile_definitions(collarmesh_python PRIVATE COLLARMESH_VERSION="${PROJECT_VERSION}")
  target_link_libraries(collarmesh_python PRIVATE collarmesh_pipeline)
  # Where FreeCAD's interpreter finds it: /usr/local/lib/python3.11/dist-packages is on Debian's
  # sys.path, FreeCAD's included.
  set(COLLARMESH_PYTHON_INSTALL_DIR
      "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
      CACHE STRING "Where `cmake --install` puts the Python module (relative to the prefix)")
  install(TARGETS collarmesh_python LIBRARY DESTINATION ${COLLARMESH_PYTHON_INSTALL_DIR})
else()
  message(WARNING "pybind11 or Python 3 development files not found: the Python module and the "
                  "FreeCAD workbench are not built (apt-get install pybind11-dev python3-dev)")
endif()

# --- freecad_mod/: the FreeCAD workbench, in the user's Mod folder, which FreeCAD and freecadcmd
# load at start ------------------------------------------------------------------------------
set(COLLARMESH_FREECAD_MOD_DIR "$ENV{HOME}/.local/share/FreeCAD/Mod"
    CACHE PATH "Where `cmake --install` puts the FreeCAD workbench CollarMesh")
install(DIRECTORY freecad_mod/CollarMesh DESTINATION ${COLLARMESH_FREECAD_MOD_DIR}
        PATTERN __pycache__ EXCLUDE)

# --- the benchmark's floor: CGAL's bulk Delaunay of a mesh's points (bench/run) -----------------
add_executable(collarmesh_floor bench/floor.cpp)
target_link_libraries(collarmesh_floor PRIVATE collarmesh_importers CGAL::CGAL CLI11::CLI11
  nlohmann_json::nlohmann_json)

# --- the bundled example part, made by the project itself ------------------------------------
add_executable(make_example_bracket examples/make_bracket.cpp)
target_include_directories(make_example_bracket SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
target_link_libraries(make_example_bracket PRIVATE TKernel TKMath TKG3d TKBRep TKGeomBase
  TKGeomAlgo TKTopAlgo TKPrim TKBO TKBool TKFillet TKXSBase TKSTEP)

if(COLLARMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COLLARMESH_FUZZ)
  add_subdirectory(fuzz)
endif()
# The groomer decides collinearity of input segments with CGAL's exact predicate.
target_link_libraries(collarmesh_groom PRIVATE CGAL::CGAL)
