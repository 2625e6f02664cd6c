# collarmesh test suite: unit tests per stage (GoogleTest through CTest), end-to-end tests of
# the command line. Corpus sweeps skip with a message where ../shared/corpus is absent.
find_package(GTest REQUIRED)
include(GoogleTest)

get_filename_component(COLLARMESH_CORPUS "${PROJECT_SOURCE_DIR}/../shared/corpus" ABSOLUTE)
set(COLLARMESH_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/data")

function(collarmesh_unit_test name)
  add_executable(${name} unit/${name}.cpp)
  target_link_libraries(${name} PRIVATE GTest::gtest_main ${ARGN})
  target_compile_definitions(${name} PRIVATE
    COLLARMESH_CORPUS="${COLLARMESH_CORPUS}" COLLARMESH_TEST_DATA="${COLLARMESH_TEST_DATA}"
    COLLARMESH_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

collarmesh_unit_test(test_import_tetgen collarmesh_read_text)
collarmesh_unit_test(test_import_medit collarmesh_read_text)
collarmesh_unit_test(test_import_surface_mesh collarmesh_read_surface)
collarmesh_unit_test(test_import_cad collarmesh_read_cad)
target_include_directories(test_import_cad SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
target_link_libraries(test_import_cad PRIVATE TKernel TKMath TKG3d TKBRep TKGeomBase TKTopAlgo
                                              TKPrim TKBO TKXSBase TKSTEP TKIGES)
collarmesh_unit_test(test_plc_builder collarmesh_importers)
collarmesh_unit_test(test_validate collarmesh_importers)
collarmesh_unit_test(test_angles collarmesh_importers)
collarmesh_unit_test(test_export_poly collarmesh_importers collarmesh_exporters)

# End-to-end: the command line on inputs the project makes, and on the corpus.
add_test(NAME e2e_inspect_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/inspect_cli.sh $<TARGET_FILE:collarmesh>
          ${COLLARMESH_TEST_DATA} ${CMAKE_CURRENT_BINARY_DIR}/e2e_inspect)
add_test(NAME e2e_example_bracket
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/example_bracket.sh $<TARGET_FILE:collarmesh>
          $<TARGET_FILE:make_example_bracket> ${CMAKE_CURRENT_BINARY_DIR}/e2e_bracket)
add_test(NAME e2e_corpus_inspect
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/corpus_inspect.sh $<TARGET_FILE:collarmesh>
          ${COLLARMESH_CORPUS} ${CMAKE_CURRENT_BINARY_DIR}/e2e_corpus)
set_tests_properties(e2e_corpus_inspect PROPERTIES TIMEOUT 1800 SKIP_RETURN_CODE 77)

# CAD parts at the PLC level; OpenCASCADE is asked directly which faces are planar.
collarmesh_unit_test(test_import_cad_plc collarmesh_importers TKernel TKMath TKBRep TKG3d TKGeomBase
                     TKGeomAlgo TKTopAlgo TKXSBase TKSTEP)
target_include_directories(test_import_cad_plc SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})

# Engine stages.
collarmesh_unit_test(test_delaunay collarmesh_delaunay)
collarmesh_unit_test(test_groom_parameters collarmesh_groom)
collarmesh_unit_test(test_groom collarmesh_groom collarmesh_importers)
collarmesh_unit_test(test_verify_mesh collarmesh_groom collarmesh_importers)
collarmesh_unit_test(test_collar collarmesh_collar collarmesh_importers)
collarmesh_unit_test(test_encroach collarmesh_refine)
collarmesh_unit_test(test_domain collarmesh_domain collarmesh_groom collarmesh_importers)
collarmesh_unit_test(test_refine collarmesh_refine collarmesh_importers)
collarmesh_unit_test(test_export_mesh collarmesh_exporters collarmesh_importers fmt::fmt)
collarmesh_unit_test(test_export_output_files collarmesh_exporters)
add_test(NAME e2e_mesh_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/mesh_cli.sh $<TARGET_FILE:collarmesh>
          ${COLLARMESH_TEST_DATA} ${CMAKE_CURRENT_BINARY_DIR}/e2e_mesh)
add_test(NAME e2e_verify_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/verify_cli.sh $<TARGET_FILE:collarmesh>
          ${COLLARMESH_TEST_DATA} ${CMAKE_CURRENT_BINARY_DIR}/e2e_verify)
set_tests_properties(e2e_verify_cli PROPERTIES SKIP_RETURN_CODE 77)
# The FEM formats read by meshio, gmsh and CalculiX.
add_test(NAME e2e_exporters_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/exporters_cli.sh $<TARGET_FILE:collarmesh>
          ${COLLARMESH_TEST_DATA} ${CMAKE_CURRENT_BINARY_DIR}/e2e_exporters)
set_tests_properties(e2e_exporters_cli PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME e2e_groom_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/groom_cli.sh $<TARGET_FILE:collarmesh>
          ${COLLARMESH_TEST_DATA} ${CMAKE_CURRENT_BINARY_DIR}/e2e_groom)
# The corpus sweep of `groom`: every file inspect accepts grooms with all five verdicts. The
# largest (bug32596_abc_0_13.step, 547188 points) takes 26 s, the whole sweep 111 s (at 4e80993).
add_test(NAME e2e_corpus_groom
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/corpus_groom.sh $<TARGET_FILE:collarmesh>
          ${COLLARMESH_CORPUS} ${CMAKE_CURRENT_BINARY_DIR}/e2e_corpus_groom)
set_tests_properties(e2e_corpus_groom PROPERTIES TIMEOUT 2400 SKIP_RETURN_CODE 77)
# Meshing corpus files, each judged by verify: a selection CI can afford (e2e/corpus_mesh.sh).
add_test(NAME e2e_corpus_mesh
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/corpus_mesh.sh $<TARGET_FILE:collarmesh>
          ${COLLARMESH_CORPUS} ${CMAKE_CURRENT_BINARY_DIR}/e2e_corpus_mesh)
set_tests_properties(e2e_corpus_mesh PROPERTIES TIMEOUT 2400 SKIP_RETURN_CODE 77)

# Determinism: the same input and options give the same bytes in every output format.
add_test(NAME e2e_limits_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/limits_cli.sh $<TARGET_FILE:collarmesh>
          ${COLLARMESH_TEST_DATA} ${CMAKE_CURRENT_BINARY_DIR}/e2e_limits)
add_test(NAME e2e_bad_input_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/bad_input_cli.sh $<TARGET_FILE:collarmesh>
          ${CMAKE_CURRENT_BINARY_DIR}/e2e_bad_input ${COLLARMESH_CORPUS})
if(COLLARMESH_SANITIZE)
  set_tests_properties(e2e_bad_input_cli PROPERTIES ENVIRONMENT
    "COLLARMESH_TEST_ULIMIT=0;ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:max_allocation_size_mb=4000:allocator_may_return_null=1")
endif()
add_test(NAME e2e_fuzz_regressions
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/fuzz_regressions.sh $<TARGET_FILE:collarmesh>
          ${COLLARMESH_TEST_DATA} ${CMAKE_CURRENT_BINARY_DIR}/e2e_fuzz_regressions)
add_test(NAME e2e_determinism
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/determinism.sh $<TARGET_FILE:collarmesh>
          ${COLLARMESH_TEST_DATA} ${COLLARMESH_CORPUS} ${CMAKE_CURRENT_BINARY_DIR}/e2e_determinism)

# The benchmark (bench/run) on small inputs: what its tables hold, not how fast anything is.
add_test(NAME e2e_bench_run
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/bench_run.sh $<TARGET_FILE:collarmesh>
          $<TARGET_FILE:collarmesh_floor> ${COLLARMESH_TEST_DATA}
          ${CMAKE_CURRENT_BINARY_DIR}/e2e_bench_run)
set_tests_properties(e2e_bench_run PROPERTIES SKIP_RETURN_CODE 77)

# The Python module (python/), run by the interpreter it is built for.
if(TARGET collarmesh_python)
  add_test(NAME python_module COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_module.py)
  set_tests_properties(python_module PROPERTIES ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:collarmesh_python>;COLLARMESH_TEST_DATA=${COLLARMESH_TEST_DATA}")
endif()

# The FreeCAD workbench (freecad_mod/CollarMesh): CollarMeshFem.make_mesh and a CalculiX analysis
# under freecadcmd, the command and its task panel in FreeCAD's GUI under Xvfb
# (tests/freecad/run.sh gives FreeCAD a user folder of its own whose Mod/CollarMesh is the source).
if(TARGET collarmesh_python)
  set(freecad_tests ${CMAKE_CURRENT_SOURCE_DIR}/freecad)
  add_test(NAME freecad_make_mesh
    COMMAND bash ${freecad_tests}/run.sh $<TARGET_FILE_DIR:collarmesh_python>
            ${freecad_tests}/test_make_mesh.py COLLARMESH_CORPUS=${COLLARMESH_CORPUS}
            TEST_WORKDIR=${CMAKE_CURRENT_BINARY_DIR}/freecad_make_mesh)
  add_test(NAME freecad_cantilever_ccx
    COMMAND bash ${freecad_tests}/run.sh $<TARGET_FILE_DIR:collarmesh_python>
            ${freecad_tests}/test_cantilever_ccx.py
            TEST_WORKDIR=${CMAKE_CURRENT_BINARY_DIR}/freecad_cantilever_ccx)
  add_test(NAME freecad_gui
    COMMAND bash ${freecad_tests}/run.sh --gui $<TARGET_FILE_DIR:collarmesh_python>
            ${freecad_tests}/test_gui.py TEST_WORKDIR=${CMAKE_CURRENT_BINARY_DIR}/freecad_gui)
  set_tests_properties(freecad_make_mesh freecad_cantilever_ccx freecad_gui PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 1800)
endif()
