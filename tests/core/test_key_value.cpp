// The one key-value reader of the model formats (terramap/core/key_value.hpp).
#include <gtest/gtest.h>

#include <string>

#include "terramap/core/error.hpp"
#include "terramap/core/key_value.hpp"

using namespace terramap;

namespace {

/// The message of the Error `f` throws ("" when it throws none).
template <typename F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(KeyValueReader, ReadsKeysValuesAndBlocksInOrder) {
  const std::string text =
      "magic 3\n"
      "# a comment\n"
      "\n"
      "name  two words \t\n"
      "size 4 -2\r\n"
      "pair 2\n"
      "raw line one\n"
      "raw line two\n"
      "pair 0\n"
      "tail\n"
      "left as it is\n";
  KeyValueReader in(text, "test file");
  in.readVersion("magic", 3);
  in.allowRepeated({"pair"});
  ASSERT_TRUE(in.next());
  EXPECT_EQ(in.key(), "name");
  EXPECT_EQ(in.rest(), "two words");
  EXPECT_EQ(in.size(), 2u);
  ASSERT_TRUE(in.next());
  EXPECT_EQ(in.key(), "size");
  in.expect(2);
  EXPECT_EQ(in.integer(0, 0, 10), 4);
  EXPECT_EQ(in.real(1), -2.0);
  ASSERT_TRUE(in.next());
  EXPECT_EQ(in.key(), "pair");
  size_t got = 0;
  EXPECT_EQ(in.rawBlock(size_t(in.oneInteger(0, 9)), got), "raw line one\nraw line two\n");
  EXPECT_EQ(got, 2u);
  ASSERT_TRUE(in.next());  // "pair" again: repeatable
  EXPECT_EQ(in.oneInteger(0, 9), 0);
  ASSERT_TRUE(in.next());
  EXPECT_EQ(in.key(), "tail");
  EXPECT_EQ(in.takeRest(), "left as it is\n");
  EXPECT_FALSE(in.next());
  EXPECT_TRUE(in.seen("size"));
  EXPECT_FALSE(in.seen("absent"));
  EXPECT_NO_THROW(in.requireKeys({"name", "size", "pair", "tail"}));
  EXPECT_EQ(errorOf([&] { in.requireKeys({"name", "absent"}); }), "test file: incomplete (no 'absent')");
}

TEST(KeyValueReader, EveryDefectIsOneMessageNamingTheKey) {
  const auto first = [](const std::string& body) {
    return errorOf([&] {
      const std::string text = "magic 1\n" + body;
      KeyValueReader in(text, "test file");
      in.readVersion("magic", 1);
      while (in.next()) {
        if (in.key() == "n") (void)in.oneInteger(0, 5);
        else if (in.key() == "x") (void)in.oneReal();
        else if (in.key() == "block") {
          size_t got = 0;
          in.rawBlock(3, got);
          if (got < 3) in.fail("block is truncated (" + std::to_string(got) + " of 3 lines)");
        } else in.unknownKey();
      }
    });
  };
  EXPECT_EQ(first("n 1\n"), "");
  EXPECT_EQ(first("n 1\nn 2\n"), "test file: duplicate key 'n'");
  EXPECT_EQ(first("n 1 2\n"), "test file: 'n' needs 1 value, got 2");
  EXPECT_EQ(first("n\n"), "test file: 'n' needs 1 value, got 0");
  EXPECT_EQ(first("n 6\n"), "test file: bad value for 'n': '6' (0 to 5)");
  EXPECT_NE(first("n 2.0\n").find("bad value for 'n': '2.0'"), std::string::npos);
  EXPECT_NE(first("x 0x10\n").find("bad value for 'x': '0x10'"), std::string::npos);
  EXPECT_NE(first("x inf\n").find("bad value for 'x': 'inf'"), std::string::npos);
  EXPECT_EQ(first("speed 3\n"), "test file: unknown key 'speed'");
  EXPECT_EQ(first("block\nonly one\n"), "test file: block is truncated (1 of 3 lines)");
  EXPECT_EQ(first(std::string(60, 'k') + " 1\n"), "test file: unknown key '" + std::string(40, 'k') + "'");
  // A text cut inside its last number would be read with a changed value.
  EXPECT_EQ(errorOf([] { KeyValueReader(std::string_view("magic 1\nx 0.77"), "test file"); }),
            "test file: the text does not end with a newline (truncated?)");
}

TEST(KeyValueReader, VersionLineIsChecked) {
  const auto version = [](const std::string& text) {
    return errorOf([&] { KeyValueReader(std::string_view(text), "test file").readVersion("magic", 2); });
  };
  EXPECT_EQ(version("magic 2\n"), "");
  EXPECT_EQ(version(""), "not a terramap test file (first word should be 'magic')");
  EXPECT_EQ(version("\nmagic 2\n"), "not a terramap test file (first word should be 'magic')");
  EXPECT_EQ(version("other 2\n"), "not a terramap test file (first word should be 'magic')");
  EXPECT_EQ(version("magic\n"), "test file: missing format version");
  EXPECT_EQ(version("magic 3\n"), "test file format version 3, this build reads 2");
  EXPECT_NE(version("magic two\n").find("test file: bad format version 'two'"), std::string::npos);
  EXPECT_EQ(version("magic 2 extra\n"), "test file: unexpected text after the format version: 'extra'");
}
