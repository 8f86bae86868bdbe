// JSON text of strings that need not be UTF-8 (file names, messages quoting them).
//
// JSON strings are Unicode; a Linux file name is any bytes ("J\xf6rg.ply" in Latin-1), and
// nlohmann's dump() throws on those (type_error.316). Every place that writes a path or a
// user's string into JSON writes it through dump_json(), which carries such bytes in one
// documented, lossless form (README, "Reliability"):
//   * each byte that is not part of a valid UTF-8 sequence becomes the 4 characters \xHH
//     (HH its value in upper-case hex): "J\xf6rg" -> "J\\xF6rg" as text;
//   * each backslash becomes two, so that a name holding the text "\xF6" is told apart;
//   * everything else, valid UTF-8 included, is unchanged.
// unescape_non_utf8() gives the bytes back.
#pragma once

#include <string>
#include <string_view>

namespace bodyskin {

// The form above; `s` as it is when it is valid UTF-8 without a backslash.
std::string escape_non_utf8(std::string_view s);
// The inverse: escape_non_utf8's output -> the original bytes (other text unchanged).
std::string unescape_non_utf8(std::string_view s);
// Whether escape_non_utf8 would change `s`.
bool needs_escape(std::string_view s);

// `j` (a nlohmann::json; a template so that core does not depend on the library) with
// every string value and object key s replaced by f(s).
template <class Json, class F>
Json map_strings(const Json& j, const F& f) {
  if (j.is_string()) return Json(f(j.template get_ref<const std::string&>()));
  if (j.is_array()) {
    Json out = Json::array();
    for (const auto& v : j) out.push_back(map_strings(v, f));
    return out;
  }
  if (j.is_object()) {
    Json out = Json::object();
    for (auto it = j.begin(); it != j.end(); ++it) out[f(it.key())] = map_strings(it.value(), f);
    return out;
  }
  return j;
}

// `j` with every string value and object key escaped as above.
template <class Json>
Json escaped_json(const Json& j) {
  return map_strings(j, [](const std::string& s) { return escape_non_utf8(s); });
}

// The inverse of escaped_json: what was read back from JSON text dump_json wrote.
template <class Json>
Json unescaped_json(const Json& j) {
  return map_strings(j, [](const std::string& s) { return unescape_non_utf8(s); });
}

// `j` as JSON text, its strings escaped (escaped_json); `indent` as nlohmann's dump().
template <class Json>
std::string dump_json(const Json& j, int indent = -1) {
  return escaped_json(j).dump(indent);
}

}  // namespace bodyskin
