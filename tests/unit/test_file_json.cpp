#include <unistd.h>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <functional>

#include "io/file.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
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

TEST_CASE("write_streamed and write_generated are atomic; a writer that fails leaves the old file",
          "[io][file]") {
  const fs::path target = scratch("streamed.csv");
  for (const auto write : {write_streamed, write_generated}) {
    write(target.string(), [](std::ostream& out) { out << "a\n1\n"; });
    CHECK(read_text(target.string()) == "a\n1\n");
    CHECK_THROWS_AS(write(target.string(),
                          [](std::ostream& out) {
                            out << "a\n2\n";
                            throw Error(ExitCode::data, "bad row", {"x"});
                          }),
                    Error);
    CHECK(read_text(target.string()) == "a\n1\n");
    for (const auto& entry : fs::directory_iterator(target.parent_path())) {
      CHECK(entry.path().filename().string().find(".tmp.") == std::string::npos);
    }
  }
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

TEST_CASE("a number that overflows a double is bad data at its first character", "[io][json]") {
  CHECK(saferoute::testing::error_message([] {
          parse_json("{\n  \"a\": [1, -2e999]\n}", "d.json");
        }) == "d.json:2:12: number out of range: '-2e999'");
  CHECK(parse_json("[1e-400]", "d.json")[0].get<double>() == 0.0);  // underflow is just 0
}

TEST_CASE("members out of their physical range name the pointer and the range", "[io][json]") {
  const JsonReader r{"p.json"};
  const Json doc = parse_json(R"({"x": [1, 2e5], "v": 3, "z": 0})", "p.json");
  CHECK(saferoute::testing::error_message([&] { r.numbers(doc["x"], "/x", 2, range::position); }) ==
        "p.json: '/x/1' = 200000 is outside the position range -100000 to 100000 m");
  CHECK(r.number(doc["v"], "/v", range::velocity) == 3.0);
  CHECK(saferoute::testing::error_message([&] { r.positive(doc["z"], "/z", range::length); }) ==
        "p.json: '/z' must be positive");
}

TEST_CASE("a reader's unexpected nlohmann exception becomes bad data", "[io][json]") {
  const Json doc = parse_json(R"({"n": "text"})", "d.json");
  const std::string message = saferoute::testing::error_message(
      [&] { guard_document("d.json", [&] { return doc["n"].get<int>(); }); });
  CHECK(message.rfind("d.json: unexpected JSON content: ", 0) == 0);
}

TEST_CASE("JSON output refuses NaN and infinities, naming the member", "[io][json]") {
  const fs::path target = scratch("nan.json");
  Json doc = {{"a", {{"b", {1.0, std::nan("")}}}}};
  CHECK(saferoute::testing::error_message([&] { write_json(target.string(), doc); },
                                          ExitCode::software) ==
        target.string() + ": refusing to write a non-finite number at '/a/b/1'");
  CHECK_FALSE(fs::exists(target));
  doc["a"]["b"][1] = 2.0;
  write_json(target.string(), doc);
  CHECK(fs::exists(target));
  fs::remove_all(target.parent_path());
}
