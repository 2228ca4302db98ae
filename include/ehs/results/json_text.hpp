// SPDX-License-Identifier: BSD-3-Clause
// The one JSON text form of every JSON file and report ehs writes (docs/outputs.md, "JSON"):
// nlohmann-json's serialiser, two-space indent, invalid UTF-8 replaced (never an exception while
// writing results), a final newline. nlohmann-json writes a non-finite number as null; the
// writers leave such a number out or write null, as docs/outputs.md says per file. Use with
// nlohmann::json (keys sorted) or nlohmann::ordered_json (keys in insertion order); the caller
// includes <nlohmann/json.hpp>.
#pragma once

#include <string>

namespace ehs::results {

template <class Json>
[[nodiscard]] std::string json_text(const Json& j) {
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

}  // namespace ehs::results
