// The chunk structure of an XDF file, checked by our own reader of the format's
// specification before libxdf sees the file: libxdf trusts every length and count it reads
// (a truncated chunk runs it past the end of its buffers) and dies in its clock
// synchronisation on a stream that holds no samples (signal 11, xdf-modules'
// example-files/empty_streams.xdf).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace saferoute::formats {

struct XdfStreamLayout {
  std::string name;                 // from the header's <name>, "" if it has none
  std::uint64_t samples = 0;        // over all its Samples chunks
  std::vector<std::size_t> chunks;  // indices into XdfLayout::chunks
};

struct XdfChunkSpan {
  std::size_t begin = 0, end = 0;  // byte offsets of the whole chunk in the file
  std::uint16_t tag = 0;
};

struct XdfLayout {
  std::vector<XdfChunkSpan> chunks;
  std::map<std::uint32_t, XdfStreamLayout> streams;  // by stream id
  std::size_t unknown_chunks = 0;                    // of a tag the specification does not define
};

// Walks every chunk and every sample of `bytes`. Error(data) naming the byte offset for
// anything libxdf could not take safely: no "XDF:" magic or file header first, a chunk
// length that is not 1, 4 or 8 bytes wide or runs past the end (a truncated file), a
// stream's chunk before its header or a second header, a header that is not well-formed
// XML with <info> at its root, a header without a channel count
// or with an unknown channel format, a Samples chunk whose samples do not fill it exactly,
// a clock offset that is not two numbers.
XdfLayout scan_xdf(std::string_view bytes, const std::string& source);

// The file without the chunks of the streams in `drop` (their headers, samples, clock
// offsets and footers) and without chunks of unknown tags (libxdf 0.99 does not skip their
// content): what libxdf reads when a stream holds no samples.
std::string without_streams(std::string_view bytes, const XdfLayout& layout,
                            const std::vector<std::uint32_t>& drop);

}  // namespace saferoute::formats
