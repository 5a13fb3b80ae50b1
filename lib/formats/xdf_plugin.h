/* The C interface of saferoute's XDF plugin (saferoute-xdf.so, lib/formats/xdf_plugin.cpp).
   libxdf is a C++ library on the shared C++ runtime; the tools that read XDF use the static
   runtime (it halves their start-up) and open the plugin only when an XDF file is read, so
   nothing C++ crosses this boundary: plain C types, and the plugin catches every exception. */
#ifndef SAFEROUTE_FORMATS_XDF_PLUGIN_H
#define SAFEROUTE_FORMATS_XDF_PLUGIN_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* One stream of the file, valid during the callback only. */
struct saferoute_xdf_stream {
  const char* name;
  const char* type;
  double nominal_rate_hz; /* 0: irregular */
  size_t channel_count;
  const char* const* labels; /* channel_count labels, "" where the file gives none */
  const char* const* units;  /* channel_count units, "" where the file gives none */
  size_t sample_count;
  const double* time_s;         /* sample_count time stamps, clock offsets applied */
  const float* const* channels; /* channel_count arrays of sample_count values (libxdf's
                                   own samples); NULL for a stream of strings */
  size_t event_count;           /* a stream of strings: its events (libxdf's eventMap) */
  const char* const* event_names;
  const double* event_times; /* clock offsets applied */
};

typedef void (*saferoute_xdf_stream_fn)(void* context, const struct saferoute_xdf_stream* stream);

/* Reads the file at `path` and calls `each` for every stream, in the file's order. Returns 0;
   or 1 if libxdf cannot read the file, -1 if the plugin failed otherwise, with a message in
   `error` (error_size bytes, NUL-terminated). libxdf's progress output is kept off stdout. */
int saferoute_xdf_read(const char* path, saferoute_xdf_stream_fn each, void* context, char* error,
                       size_t error_size);

#define SAFEROUTE_XDF_READ_SYMBOL "saferoute_xdf_read"

#ifdef __cplusplus
}
#endif

#endif
