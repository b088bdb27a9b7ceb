// libzip on demand: skelarm does not link libzip (which maps libcrypto and libbz2 at start-up,
// ~0.7 ms of every process, measured by tools/startup-bench.py); these definitions of the
// libzip functions that statelog_file.cpp calls to read a log open libzip.so.4 with dlopen at
// the first call and forward to it (logs are written by npz_writer.cpp with zlib alone). <zip.h>
// checks each signature. A new libzip call in io needs one line here (the link fails with
// "undefined reference to zip_…" until it has one).

#include <dlfcn.h>
#include <zip.h>

#include <stdexcept>
#include <string>

namespace {

constexpr const char* kLibzip = "libzip.so.4";

void* libzip_symbol(const char* name) {
  // Never closed; a failed open is tried again at the next call.
  static void* const handle = [] {
    void* h = ::dlopen(kLibzip, RTLD_NOW | RTLD_LOCAL);
    if (h == nullptr) {
      const char* why = ::dlerror();
      throw std::runtime_error(std::string("cannot load ") + kLibzip + " (" +
                               (why != nullptr ? why : "dlopen failed") +
                               "; Debian package libzip4)");
    }
    return h;
  }();
  void* p = ::dlsym(handle, name);
  if (p == nullptr) throw std::runtime_error(std::string(kLibzip) + ": " + name + " not exported");
  return p;
}

}  // namespace

// Defines libzip's `name` as a call of the same function in libzip.so.4 (looked up once).
#define SKELARM_LIBZIP_FORWARD(result, name, params, args)                            \
  extern "C" result name params {                                                     \
    static const auto fn = reinterpret_cast<decltype(&::name)>(libzip_symbol(#name)); \
    return fn args;                                                                   \
  }

// clang-format off
SKELARM_LIBZIP_FORWARD(void, zip_discard, (zip_t* a), (a))
SKELARM_LIBZIP_FORWARD(int, zip_error_code_zip, (const zip_error_t* a), (a))
SKELARM_LIBZIP_FORWARD(void, zip_error_fini, (zip_error_t* a), (a))
SKELARM_LIBZIP_FORWARD(void, zip_error_init, (zip_error_t* a), (a))
SKELARM_LIBZIP_FORWARD(const char*, zip_error_strerror, (zip_error_t* a), (a))
SKELARM_LIBZIP_FORWARD(int, zip_fclose, (zip_file_t* a), (a))
SKELARM_LIBZIP_FORWARD(const char*, zip_file_strerror, (zip_file_t* a), (a))
SKELARM_LIBZIP_FORWARD(zip_file_t*, zip_fopen_index, (zip_t* a, zip_uint64_t b, zip_flags_t c), (a, b, c))
SKELARM_LIBZIP_FORWARD(zip_int64_t, zip_fread, (zip_file_t* a, void* b, zip_uint64_t c), (a, b, c))
SKELARM_LIBZIP_FORWARD(zip_int64_t, zip_get_num_entries, (zip_t* a, zip_flags_t b), (a, b))
SKELARM_LIBZIP_FORWARD(zip_t*, zip_open_from_source, (zip_source_t* a, int b, zip_error_t* c), (a, b, c))
SKELARM_LIBZIP_FORWARD(zip_source_t*, zip_source_buffer_create, (const void* a, zip_uint64_t b, int c, zip_error_t* d), (a, b, c, d))
SKELARM_LIBZIP_FORWARD(void, zip_source_free, (zip_source_t* a), (a))
SKELARM_LIBZIP_FORWARD(int, zip_stat_index, (zip_t* a, zip_uint64_t b, zip_flags_t c, zip_stat_t* d), (a, b, c, d))
SKELARM_LIBZIP_FORWARD(void, zip_stat_init, (zip_stat_t* a), (a))
SKELARM_LIBZIP_FORWARD(const char*, zip_strerror, (zip_t* a), (a))
// clang-format on
