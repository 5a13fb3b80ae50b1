// Helpers shared by the unit tests.
#pragma once

#include <catch2/catch.hpp>
#include <functional>
#include <string>

#include "io/error.hpp"
#include "io/log.hpp"

namespace saferoute::testing {

// The full message ("file:line:col: what") of the io::Error that `f` throws; the error's
// exit code must be `code`. Fails the test if nothing is thrown.
inline std::string error_message(const std::function<void()>& f,
                                 io::ExitCode code = io::ExitCode::data) {
  try {
    f();
  } catch (const io::Error& e) {
    CHECK(static_cast<int>(e.code()) == static_cast<int>(code));
    return io::spelled(e.what());  // as the tool prints it (options spelled "--key")
  }
  FAIL("no error thrown");
  return {};
}

}  // namespace saferoute::testing
