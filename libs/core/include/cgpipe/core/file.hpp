// Whole-file reading with a size limit, and atomic writing (SPEC.md section 2): output goes
// to a temporary file beside the target and is renamed over it only when complete, so a
// failed run leaves no partial file and never clobbers an existing one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace cgpipe {

inline constexpr size_t kMaxInputFileBytes = size_t(4) << 30;  // 4 GiB

// Reads a whole file; throws Error(path) when it cannot be opened or is too large.
std::string read_file(const std::string& path, size_t max_bytes = kMaxInputFileBytes);

// Writes `data` to `path` atomically; throws Error(path) on failure.
void write_file_atomic(const std::string& path, std::span<const uint8_t> data);
void write_file_atomic(const std::string& path, std::string_view data);

// Streaming atomic writer for large outputs: write() appends, commit() renames into place.
// Destroying an uncommitted AtomicFile deletes the temporary file.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t n);
  void write(std::string_view s) { write(s.data(), s.size()); }
  void commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string tmp_;
  int fd_ = -1;
};

// The extension of a path, lower-case, without the dot ("" when none).
std::string file_extension(std::string_view path);
// The directory part of a path ("" when none), for resolving relative references.
std::string parent_directory(std::string_view path);
// `ref` resolved relative to the directory of `base_file` (absolute refs unchanged).
std::string resolve_relative(std::string_view base_file, std::string_view ref);

}  // namespace cgpipe
