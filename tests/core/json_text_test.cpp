// JSON text of non-UTF-8 strings (issue 11, 10): file names such as "J\xf6rg.ply" crashed
// every command that wrote them into JSON (nlohmann type_error.316).
#include "core/json_text.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

namespace bodyskin {
namespace {

TEST(JsonText, InvalidBytesBecomeHexEscapesAndBackslashesDouble) {
  EXPECT_EQ(escape_non_utf8("J\xf6rg.ply"), "J\\xF6rg.ply");
  EXPECT_EQ(escape_non_utf8("a\\b"), "a\\\\b");
  EXPECT_EQ(escape_non_utf8("J\\xF6rg"), "J\\\\xF6rg");  // the text, told apart from the byte
  // Valid UTF-8 is kept, whatever its length: ö (2 bytes), € (3), 😀 (4).
  EXPECT_EQ(escape_non_utf8("J\xc3\xb6rg \xe2\x82\xac \xf0\x9f\x98\x80"),
            "J\xc3\xb6rg \xe2\x82\xac \xf0\x9f\x98\x80");
  EXPECT_FALSE(needs_escape("J\xc3\xb6rg.ply"));
  // Overlong forms, surrogates, beyond U+10FFFF, truncated sequences: each byte escaped.
  EXPECT_EQ(escape_non_utf8("\xc0\xaf"), "\\xC0\\xAF");
  EXPECT_EQ(escape_non_utf8("\xed\xa0\x80"), "\\xED\\xA0\\x80");
  EXPECT_EQ(escape_non_utf8("\xf4\x90\x80\x80"), "\\xF4\\x90\\x80\\x80");
  EXPECT_EQ(escape_non_utf8("ab\xe2\x82"), "ab\\xE2\\x82");
}

TEST(JsonText, EscapingIsLosslessOnRandomBytes) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 40);
  for (int t = 0; t < 2000; ++t) {
    std::string s(static_cast<std::size_t>(len(rng)), '\0');
    for (char& c : s) c = static_cast<char>(t % 3 == 0 ? "\\x4F"[byte(rng) % 4] : byte(rng));
    const std::string e = escape_non_utf8(s);
    EXPECT_EQ(unescape_non_utf8(e), s);
    EXPECT_NO_THROW((void)nlohmann::json(e).dump());  // valid UTF-8
  }
}

TEST(JsonText, DumpJsonEscapesEveryStringAndKeyAndReadsBack) {
  nlohmann::json j;
  j["scan"] = "/data/J\xf6rg.ply";
  j["outputs"] = {"a.stl", "J\xf6rg.step"};
  j["nested"]["J\xf6rg"] = {{"error", "J\xf6rg: line 1"}, {"n", 3}};
  EXPECT_THROW((void)j.dump(), nlohmann::json::type_error);  // what crashed the commands
  const std::string text = dump_json(j, 2);
  const nlohmann::json back = nlohmann::json::parse(text);
  EXPECT_EQ(back["scan"], "/data/J\\xF6rg.ply");
  EXPECT_EQ(back["outputs"][1], "J\\xF6rg.step");
  EXPECT_EQ(back["nested"]["J\\xF6rg"]["n"], 3);
  EXPECT_EQ(unescaped_json(back), j);
  // Ordered objects keep their order.
  nlohmann::ordered_json o;
  o["z"] = "\xff";
  o["a"] = 1;
  EXPECT_EQ(dump_json(o), "{\"z\":\"\\\\xFF\",\"a\":1}");
}

}  // namespace
}  // namespace bodyskin
