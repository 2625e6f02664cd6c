// Command line: the inspect report, as JSON and as text. Both say the same things.
#pragma once

#include "inspect.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>

namespace collarmesh::cli {

nlohmann::ordered_json to_json(const InspectResult& r);
nlohmann::ordered_json to_json(const InputError& e);
void print_text(const InspectResult& r, std::FILE* out);

} // namespace collarmesh::cli
