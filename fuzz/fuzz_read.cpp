// Fuzzing: one reader, through `collarmesh inspect`'s whole path (read, PLC build, validation,
// angles). Built once per format, FUZZ_EXTENSION naming it ("off", "poly", "step", ...): the
// bytes are written to a file of that extension and inspected. What the readers may answer is
// an InputError (unreadable, malformed, with file and line); anything else is a finding: an
// exception of another type aborts, and ASan, UBSan and libFuzzer catch the rest.
#include "fuzz_support.hpp"

#include "inspect.hpp"

#include "collarmesh/errors.hpp"

#include <cstddef>
#include <cstdint>

#ifndef FUZZ_EXTENSION
#error "FUZZ_EXTENSION names the format of this target"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  collarmesh::cli::InspectOptions options;
  options.file = collarmesh::fuzz::write_input(data, size, FUZZ_EXTENSION);
  options.read.cad_timeout_seconds = 20; // a STEP file that hangs OpenCASCADE is its bug
  collarmesh::fuzz::expect_only_input_errors([&] { collarmesh::cli::run_inspect(options); });
  return 0;
}
