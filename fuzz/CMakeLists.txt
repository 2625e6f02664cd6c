# Fuzzing (issue 7): libFuzzer targets, built with clang, ASan and UBSan (the top-level
# COLLARMESH_FUZZ). One target per reader, through `inspect`'s whole path, and one for the
# pipeline on PLCs decoded from the bytes. fuzz/run builds them and runs each for a while.
set(COLLARMESH_FUZZ_FORMATS poly smesh node mesh off obj stl ply step)
add_custom_target(fuzz_all)
foreach(format ${COLLARMESH_FUZZ_FORMATS})
  add_executable(fuzz_read_${format} fuzz_read.cpp)
  target_compile_definitions(fuzz_read_${format} PRIVATE FUZZ_EXTENSION="${format}")
  target_link_libraries(fuzz_read_${format} PRIVATE collarmesh_pipeline)
  target_link_options(fuzz_read_${format} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all fuzz_read_${format})
endforeach()
add_executable(fuzz_mesh fuzz_mesh.cpp)
target_link_libraries(fuzz_mesh PRIVATE collarmesh_pipeline fmt::fmt)
target_link_options(fuzz_mesh PRIVATE -fsanitize=fuzzer)
add_dependencies(fuzz_all fuzz_mesh)
