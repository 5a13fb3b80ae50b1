#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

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

namespace {
bool is_root() {
  return ::geteuid() == 0;
}
}  // namespace

TEST_CASE("read_text reads a named pipe to its end", "[io][file]") {
  const fs::path fifo = scratch("in.fifo");
  fs::remove(fifo);
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  std::string text(300000, 'x');  // more than a pipe's buffer
  text += "\nend\n";
  std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << text; });
  CHECK(read_text(fifo.string()) == text);
  writer.join();
  fs::remove_all(fifo.parent_path());
}

TEST_CASE("resolve_output follows links to what a write reaches", "[io][output]") {
  CHECK(resolve_output("-").kind == OutputTarget::Kind::standard_output);
  CHECK(resolve_output("/dev/stdout").kind == OutputTarget::Kind::descriptor);
  CHECK(resolve_output("/dev/stdout").descriptor == 1);
  CHECK(resolve_output("/dev/fd/7").descriptor == 7);
  CHECK(resolve_output("/dev/null").kind == OutputTarget::Kind::direct);
  const fs::path link = scratch("to-stdout");
  fs::remove(link);
  fs::create_symlink("/proc/self/fd/1", link);
  CHECK(resolve_output(link.string()).kind == OutputTarget::Kind::descriptor);
  const fs::path target = scratch("real.csv"), file_link = scratch("link.csv");
  fs::remove(file_link);
  fs::create_symlink(target.filename(), file_link);  // relative, and dangling for now
  const OutputTarget t = resolve_output(file_link.string());
  CHECK(t.kind == OutputTarget::Kind::replaced);
  CHECK(t.path == target.string());
  saferoute::testing::error_message([] { resolve_output(fs::temp_directory_path().string()); },
                                    ExitCode::io);
  fs::remove_all(target.parent_path());
}

TEST_CASE("an output through a symbolic link replaces its target and keeps the link",
          "[io][output]") {
  const fs::path target = scratch("target.csv"), link = scratch("link.csv");
  write_text(target.string(), "old\n");
  fs::remove(link);
  fs::create_symlink(target, link);
  write_text(link.string(), "new\n");
  CHECK(fs::is_symlink(link));
  CHECK(read_text(target.string()) == "new\n");
  fs::remove_all(target.parent_path());
}

TEST_CASE("an output to a FIFO is streamed to its reader, no temporary beside it", "[io][output]") {
  const fs::path fifo = scratch("out.fifo");
  fs::remove(fifo);
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  std::string received;
  std::thread reader([&] { received = read_text(fifo.string()); });
  write_generated(fifo.string(), [](std::ostream& out) {
    for (int i = 0; i < 20000; ++i) out << i << '\n';
  });
  reader.join();
  CHECK(received.size() > 100000);
  CHECK(received.substr(0, 4) == "0\n1\n");
  CHECK(fs::is_fifo(fifo));
  for (const auto& entry : fs::directory_iterator(fifo.parent_path()))
    CHECK(entry.path().filename().string().find(".tmp.") == std::string::npos);
  fs::remove_all(fifo.parent_path());
}

TEST_CASE("a full device is an I/O error naming it, and the set's other outputs are not written",
          "[io][output]") {
  if (!is_root()) {
    WARN("skipped: mknod of a full device needs root");
    return;
  }
  const fs::path full = scratch("full"), other = scratch("other.csv");
  fs::remove(full);
  REQUIRE(::mknod(full.c_str(), S_IFCHR | 0600, makedev(1, 7)) == 0);  // as /dev/full
  {
    OutputSet set;
    set.add_text(other.string(), "a\n");
    set.add_text(full.string(), "b\n");
    const std::string message =
        saferoute::testing::error_message([&] { set.commit(); }, ExitCode::io);
    CHECK(message.find(full.string()) != std::string::npos);
    CHECK(message.find("No space left") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(other));
  CHECK(fs::is_character_file(full));  // the node stays a node
  for (const auto& entry : fs::directory_iterator(full.parent_path()))
    CHECK(entry.path().filename().string().find(".tmp.") == std::string::npos);
  fs::remove_all(full.parent_path());
}

TEST_CASE("an output set whose writer fails leaves none of its files", "[io][output]") {
  const fs::path a = scratch("a.csv"), b = scratch("b.csv");
  {
    OutputSet set;
    set.add_text(a.string(), "a\n");
    CHECK_THROWS_AS(
        set.add_generated(b.string(), [](std::ostream&) { throw Error(ExitCode::data, "bad"); }),
        Error);
  }
  CHECK_FALSE(fs::exists(a));
  CHECK_FALSE(fs::exists(b));
  CHECK(fs::is_empty(a.parent_path()));
  fs::remove_all(a.parent_path());
}

TEST_CASE("check_no_overlap refuses an output on an input, however it is named", "[io][output]") {
  const fs::path input = scratch("in.csv");
  write_text(input.string(), "x\n");
  const fs::path hard = scratch("hard.csv"), soft = scratch("soft.csv");
  fs::remove(hard);
  fs::remove(soft);
  fs::create_hard_link(input, hard);
  fs::create_symlink(input, soft);
  const std::string dotted =
      (input.parent_path() / ".." / input.parent_path().filename() / input.filename()).string();
  for (const std::string& out : {input.string(), hard.string(), soft.string(), dotted}) {
    const std::string message = saferoute::testing::error_message(
        [&] {
          check_no_overlap({{"input", input.string()}}, {{"-o", out}});
        },
        ExitCode::usage);
    CHECK(message.find("would overwrite an input (input " + input.string() + ")") !=
          std::string::npos);
  }
  // Two outputs to one new file.
  const std::string fresh = scratch("new.csv").string();
  saferoute::testing::error_message(
      [&] {
        check_no_overlap({}, {{"-o", fresh}, {"--report", fresh}});
      },
      ExitCode::usage);
  // Devices, descriptors and stdout are no files to overwrite.
  check_no_overlap({{"input", "-"}},
                   {{"-o", "-"}, {"--report", "/dev/null"}, {"--x", "/dev/null"}});
  check_no_overlap({{"input", input.string()}}, {{"-o", scratch("other.csv").string()}});
  fs::remove_all(input.parent_path());
}

TEST_CASE("check_writable fails at once for a missing folder", "[io][output]") {
  const std::string message = saferoute::testing::error_message(
      [] { check_writable("/no/such/folder/out.csv"); }, ExitCode::io);
  CHECK(message.find("no such folder") != std::string::npos);
  check_writable(scratch("fine.csv").string());
  check_writable("-");
  check_writable("/dev/null");
  fs::remove_all(scratch("").parent_path());
}

TEST_CASE("a replaced file keeps its permissions", "[io][output]") {
  const fs::path target = scratch("private.csv");
  write_text(target.string(), "old\n");
  fs::permissions(target, fs::perms::owner_read | fs::perms::owner_write);
  write_text(target.string(), "new\n");
  CHECK(fs::status(target).permissions() == (fs::perms::owner_read | fs::perms::owner_write));
  CHECK(read_text(target.string()) == "new\n");
  fs::remove_all(target.parent_path());
}
