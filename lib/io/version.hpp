#pragma once
namespace saferoute {
// The toolchain's version, reported by --version and recorded in the files tools write.
inline constexpr const char* kVersion = "0.1.0";
}  // namespace saferoute
