// The header of an EDF or BDF file (Kemp et al. 1992; BioSemi's 24-bit variant), checked by
// our own reader of the specification before libbiosig opens the file: libbiosig trusts
// the header's fields and its own guess of the format from the content (a damaged EDF
// header it took for another format crashed it inside fread, found by make fuzz).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace saferoute::formats {

struct EdfHeader {
  bool bdf = false;       // BDF: 24-bit samples; else EDF, 16-bit
  long long records = 0;  // data records the file holds (the header's, or counted for -1)
  double record_duration_s = 0.0;
  std::vector<long long> samples_per_record;  // per signal
};

// True if `start` (the file's first bytes) is an EDF's or a BDF's version field.
bool looks_like_edf(std::string_view start);

// The header of `header` (the file's first bytes: at least the whole header when the file
// is long enough) of a file of `file_size` bytes. Error(data) naming the field: a version
// that is neither EDF's nor BDF's, a header size that is not 256 (1 + signals) bytes, a
// count, duration, sample count or range that is not a number in its range, a physical
// range of zero width, or a file shorter than its header and its records.
EdfHeader check_edf_header(std::string_view header, std::uint64_t file_size,
                           const std::string& source);

// Reads the header of the file at `path` and checks it (check_edf_header).
EdfHeader read_edf_header(const std::string& path);

}  // namespace saferoute::formats
