#include "formats/xdf_chunks.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <map>
#include <optional>
#include <vector>

#include "io/error.hpp"

namespace saferoute::formats {
namespace {

// The chunk tags of the specification (github.com/sccn/xdf/wiki/Specifications).
enum Tag : std::uint16_t {
  file_header = 1,
  stream_header = 2,
  samples = 3,
  clock_offset = 4,
  boundary = 5,
  stream_footer = 6,
};

constexpr std::uint64_t kMostChannels = 1 << 20;

// A cursor over the file's bytes that fails with the offset where it ran out.
struct Reader {
  std::string_view bytes;
  const std::string& source;
  std::size_t at = 0;
  std::size_t chunk_end = 0;  // of the chunk being read, once its length is known

  [[noreturn]] void fail(const std::string& what, std::size_t where) const {
    io::fail_data("XDF byte " + std::to_string(where) + ": " + what, {source});
  }
  void need(std::uint64_t n, std::size_t end, const char* what) const {
    if (n > end - at)
      fail(std::string(what) + " runs past the end of " +
               (end == chunk_end ? "its chunk" : "the file (truncated?)"),
           at);
  }
  std::uint64_t little_endian(int width, std::size_t end, const char* what) {
    need(static_cast<std::uint64_t>(width), end, what);
    std::uint64_t value = 0;
    for (int i = width - 1; i >= 0; --i)
      value = value << 8 | static_cast<unsigned char>(bytes[at + static_cast<std::size_t>(i)]);
    at += static_cast<std::size_t>(width);
    return value;
  }
  // A length or a count: a byte saying 1, 4 or 8, then that many bytes.
  std::uint64_t variable_length(std::size_t end, const char* what) {
    const std::size_t where = at;
    const auto width = static_cast<int>(little_endian(1, end, what));
    if (width != 1 && width != 4 && width != 8)
      fail(std::string(what) + " is " + std::to_string(width) + " bytes wide (1, 4 or 8)", where);
    return little_endian(width, end, what);
  }
};

std::string_view trimmed(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front())))
    text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())))
    text.remove_suffix(1);
  return text;
}

// The elements directly inside a stream header's root <info>, each (the first of a name)
// with its text as pugixml gives it to libxdf: untrimmed, "" for an empty element. Nothing
// when the header is not well-formed XML with a single <info> at its root, where libxdf's
// parse and ours could disagree (a header libxdf reads as no channel format makes it read
// the samples as chunks).
std::optional<std::map<std::string, std::string, std::less<>>> info_fields(std::string_view xml) {
  std::map<std::string, std::string, std::less<>> fields;
  std::vector<std::string_view> open;  // the elements open at `at`
  bool root = false;
  std::size_t at = 0;
  const auto skip_past = [&](std::string_view end) {
    const std::size_t found = xml.find(end, at);
    if (found == std::string_view::npos) return false;
    at = found + end.size();
    return true;
  };
  for (;;) {
    const std::size_t lt = xml.find('<', at);
    if (lt == std::string_view::npos) break;
    if (open.empty() && !trimmed(xml.substr(at, lt - at)).empty()) return std::nullopt;
    at = lt;
    const std::string_view rest = xml.substr(at);
    if (rest.starts_with("<?")) {
      if (!skip_past("?>")) return std::nullopt;
    } else if (rest.starts_with("<!--")) {
      if (!skip_past("-->")) return std::nullopt;
    } else if (rest.starts_with("<![CDATA[")) {
      if (open.empty() || !skip_past("]]>")) return std::nullopt;
    } else if (rest.starts_with("<!")) {
      if (!skip_past(">")) return std::nullopt;
    } else {
      const std::size_t gt = xml.find('>', at);
      if (gt == std::string_view::npos) return std::nullopt;
      const bool closing = rest.starts_with("</");
      const bool empty = !closing && xml[gt - 1] == '/';
      std::string_view tag =
          xml.substr(at + (closing ? 2 : 1), gt - at - (closing ? 2 : 1) - (empty ? 1 : 0));
      const std::string_view name = tag.substr(0, tag.find_first_of(" \t\r\n"));
      if (name.empty()) return std::nullopt;
      at = gt + 1;
      if (closing) {
        if (open.empty() || open.back() != trimmed(tag)) return std::nullopt;
        open.pop_back();
        continue;
      }
      if (open.empty()) {
        if (root || name != "info") return std::nullopt;
        root = true;
      }
      if (open.size() == 1 && !fields.contains(name)) {
        const std::size_t text_end = empty ? at : xml.find('<', at);
        fields.emplace(std::string(name), std::string(xml.substr(at, text_end - at)));
      }
      if (!empty) open.push_back(name);
    }
  }
  if (!root || !open.empty() || !trimmed(xml.substr(at)).empty()) return std::nullopt;
  return fields;
}

// What a stream's header says of its samples: channels, and bytes per value (0: strings).
struct SampleShape {
  std::uint64_t channels = 0;
  int value_bytes = 0;
};

SampleShape shape_of(const std::map<std::string, std::string, std::less<>>& fields, const Reader& r,
                     std::size_t where) {
  SampleShape shape;
  const auto field = [&](const char* name) {
    const auto found = fields.find(name);
    return found == fields.end() ? std::string() : found->second;
  };
  const std::string count(trimmed(field("channel_count")));
  const auto [end, ec] = std::from_chars(count.data(), count.data() + count.size(), shape.channels);
  if (count.empty() || ec != std::errc() || end != count.data() + count.size() ||
      shape.channels == 0 || shape.channels > kMostChannels)
    r.fail("a stream header without a channel count from 1 to 1048576 ('" + count + "')", where);
  const std::string format = field("channel_format");
  const std::pair<const char*, int> sizes[] = {{"float32", 4}, {"double64", 8}, {"string", 0},
                                               {"int8", 1},    {"int16", 2},    {"int32", 4},
                                               {"int64", 8}};
  for (const auto& [name, bytes] : sizes)
    if (format == name) {
      shape.value_bytes = bytes;
      return shape;
    }
  r.fail("a stream header with an unknown channel format '" + format + "'", where);
}

// Walks the samples of a Samples chunk's content (after the stream id) to its end.
std::uint64_t count_samples(Reader& r, std::size_t end, const SampleShape& shape) {
  const std::uint64_t count = r.variable_length(end, "the sample count");
  for (std::uint64_t s = 0; s < count; ++s) {
    const std::size_t where = r.at;
    const std::uint64_t stamp = r.little_endian(1, end, "a sample");
    if (stamp != 0 && stamp != 8)
      r.fail("a time stamp " + std::to_string(stamp) + " bytes wide (0 or 8)", where);
    r.need(stamp, end, "a time stamp");
    r.at += stamp;
    if (shape.value_bytes > 0) {
      r.need(shape.channels * static_cast<std::uint64_t>(shape.value_bytes), end, "a sample");
      r.at += shape.channels * static_cast<std::uint64_t>(shape.value_bytes);
      continue;
    }
    for (std::uint64_t c = 0; c < shape.channels; ++c) {
      const std::uint64_t length = r.variable_length(end, "a string's length");
      r.need(length, end, "a string");
      r.at += length;
    }
  }
  if (r.at != end)
    r.fail("bytes left after the chunk's " + std::to_string(count) + " samples", r.at);
  return count;
}

}  // namespace

XdfLayout scan_xdf(std::string_view bytes, const std::string& source) {
  Reader r{bytes, source};
  if (!bytes.starts_with("XDF:")) r.fail("not an XDF file (no 'XDF:' at its start)", 0);
  r.at = 4;
  XdfLayout layout;
  std::map<std::uint32_t, SampleShape> shapes;
  while (r.at < bytes.size()) {
    const std::size_t begin = r.at;
    const std::uint64_t length = r.variable_length(bytes.size(), "a chunk's length");
    if (length < 2) r.fail("a chunk shorter than its tag", begin);
    r.need(length, bytes.size(), "the chunk");
    const std::size_t end = r.at + length;
    r.chunk_end = end;
    const auto tag = static_cast<std::uint16_t>(r.little_endian(2, end, "the tag"));
    if (layout.chunks.empty() && tag != file_header)
      r.fail("the first chunk is not the file header", begin);
    layout.chunks.push_back({begin, end, tag});
    if (tag < file_header || tag > stream_footer) ++layout.unknown_chunks;
    if (tag == stream_header || tag == samples || tag == clock_offset || tag == stream_footer) {
      const auto id = static_cast<std::uint32_t>(r.little_endian(4, end, "the stream id"));
      const bool known = shapes.contains(id);
      if (tag == stream_header && known)
        r.fail("a second header of stream " + std::to_string(id), begin);
      if (tag != stream_header && !known)
        r.fail("a chunk of stream " + std::to_string(id) + " before its header", begin);
      XdfStreamLayout& stream = layout.streams[id];
      stream.chunks.push_back(layout.chunks.size() - 1);
      const std::string_view content = bytes.substr(r.at, end - r.at);
      if (tag == stream_header) {
        // Zero bytes only at the end (padding): within the text, libxdf's parser and ours
        // could take it to end in different places.
        const std::string_view xml = content.substr(0, content.find('\0'));
        const bool padded = content.find_first_not_of('\0', xml.size()) == std::string_view::npos;
        const auto fields = padded ? info_fields(xml) : std::nullopt;
        if (!fields)
          r.fail("a stream header that is not well-formed XML with <info> at its root", begin);
        shapes[id] = shape_of(*fields, r, begin);
        if (const auto name = fields->find("name"); name != fields->end())
          stream.name = trimmed(name->second);
      } else if (tag == samples) {
        stream.samples += count_samples(r, end, shapes[id]);
      } else if (tag == clock_offset && content.size() != 16) {
        r.fail(
            "a clock offset of " + std::to_string(content.size()) + " bytes (two 8-byte numbers)",
            begin);
      }
    }
    r.at = end;
  }
  return layout;
}

std::string without_streams(std::string_view bytes, const XdfLayout& layout,
                            const std::vector<std::uint32_t>& drop) {
  std::vector<bool> dropped(layout.chunks.size(), false);
  for (std::size_t c = 0; c < layout.chunks.size(); ++c)
    dropped[c] = layout.chunks[c].tag < file_header || layout.chunks[c].tag > stream_footer;
  for (const std::uint32_t id : drop)
    if (const auto s = layout.streams.find(id); s != layout.streams.end())
      for (const std::size_t c : s->second.chunks) dropped[c] = true;
  std::string out(bytes.substr(0, 4));
  for (std::size_t c = 0; c < layout.chunks.size(); ++c)
    if (!dropped[c])
      out.append(
          bytes.substr(layout.chunks[c].begin, layout.chunks[c].end - layout.chunks[c].begin));
  return out;
}

}  // namespace saferoute::formats
