#include <unistd.h>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <functional>

#include "io/file.hpp"
#include "io/json.hpp"
#include "support.hpp"

namespace fs = std::filesystem;
using namespace saferoute::io;

namespace {
fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("saferoute-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}
}  // namespace

TEST_CASE("read_text reports missing input as 66", "[io][file]") {
  saferoute::testing::error_message([] { read_text("/no/such/file.csv"); }, ExitCode::no_input);
  saferoute::testing::error_message([] { read_text(fs::temp_directory_path().string()); },
                                    ExitCode::no_input);
}

TEST_CASE("write_text is atomic", "[io][file]") {
  const fs::path target = scratch("out.csv");
  write_text(target.string(), "first\n");
  CHECK(read_text(target.string()) == "first\n");
  write_text(target.string(), "second\n");
  CHECK(read_text(target.string()) == "second\n");
  for (const auto& entry : fs::directory_iterator(target.parent_path())) {
    CHECK(entry.path().filename().string().find(".tmp.") == std::string::npos);
  }
  // A target that cannot be created is an I/O error, and leaves nothing behind.
  saferoute::testing::error_message([] { write_text("/no/such/dir/out.csv", "x"); }, ExitCode::io);
  CHECK_FALSE(fs::exists("/no/such/dir/out.csv"));
  fs::remove_all(target.parent_path());
}

TEST_CASE("JSON syntax errors name line and column", "[io][json]") {
  try {
    parse_json("{\n  \"a\": 1,\n  \"b\": ]\n}", "doc.json");
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(e.code() == ExitCode::data);
    CHECK(std::string(e.what()).rfind("doc.json:3:8: invalid JSON", 0) == 0);
  }
  const Json doc = parse_json(R"({"a": {"b": 2}, "s": "x"})", "doc.json");
  CHECK(require_number(doc["a"], "b", "doc.json", "/a") == 2.0);
  saferoute::testing::error_message([&] { require_member(doc, "c", "doc.json"); });
  saferoute::testing::error_message([&] { require_number(doc, "s", "doc.json"); });
}

TEST_CASE("Error formats its location", "[io][error]") {
  CHECK(std::string(Error(ExitCode::data, "bad", {"f.csv", 3, 7}).what()) == "f.csv:3:7: bad");
  CHECK(std::string(Error(ExitCode::data, "bad", {"f.csv", 3, 0}).what()) == "f.csv:3: bad");
  CHECK(std::string(Error(ExitCode::data, "bad", {"f.csv"}).what()) == "f.csv: bad");
  CHECK(std::string(Error(ExitCode::usage, "bad").what()) == "bad");
}
