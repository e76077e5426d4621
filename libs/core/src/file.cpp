#include "cgpipe/core/file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>

#include "cgpipe/core/error.hpp"

namespace cgpipe {

std::string read_file(const std::string& path, size_t max_bytes) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(fmt::format("cannot open: {}", std::strerror(errno)), path);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || S_ISDIR(st.st_mode)) {
    ::close(fd);
    throw Error("cannot read: not a regular file", path);
  }
  std::string out;
  if (S_ISREG(st.st_mode)) {
    if (size_t(st.st_size) > max_bytes) {
      ::close(fd);
      throw Error(fmt::format("file too large ({} bytes, limit {})", st.st_size, max_bytes), path);
    }
    out.reserve(size_t(st.st_size));
  }
  char buf[1 << 16];
  for (;;) {
    ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      int err = errno;
      ::close(fd);
      throw Error(fmt::format("read failed: {}", std::strerror(err)), path);
    }
    if (n == 0) break;
    if (out.size() + size_t(n) > max_bytes) {
      ::close(fd);
      throw Error(fmt::format("file too large (limit {} bytes)", max_bytes), path);
    }
    out.append(buf, size_t(n));
  }
  ::close(fd);
  return out;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  std::random_device rd;
  for (int attempt = 0; attempt < 16 && fd_ < 0; ++attempt) {
    tmp_ = fmt::format("{}.tmp-{:08x}", path_, rd());
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd_ < 0 && errno != EEXIST) break;
  }
  if (fd_ < 0) throw Error(fmt::format("cannot create output: {}", std::strerror(errno)), path_);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(tmp_.c_str());
  }
}

void AtomicFile::write(const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    ssize_t w = ::write(fd_, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw Error(fmt::format("write failed: {}", std::strerror(errno)), path_);
    }
    p += w;
    n -= size_t(w);
  }
}

void AtomicFile::commit() {
  if (::close(fd_) != 0) {
    fd_ = -1;
    ::unlink(tmp_.c_str());
    throw Error(fmt::format("write failed: {}", std::strerror(errno)), path_);
  }
  fd_ = -1;
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    int err = errno;
    ::unlink(tmp_.c_str());
    throw Error(fmt::format("cannot write output: {}", std::strerror(err)), path_);
  }
}

void write_file_atomic(const std::string& path, std::span<const uint8_t> data) {
  AtomicFile f(path);
  f.write(data.data(), data.size());
  f.commit();
}

void write_file_atomic(const std::string& path, std::string_view data) {
  AtomicFile f(path);
  f.write(data);
  f.commit();
}

std::string file_extension(std::string_view path) {
  size_t slash = path.find_last_of('/');
  size_t dot = path.find_last_of('.');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) return {};
  std::string ext(path.substr(dot + 1));
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::string parent_directory(std::string_view path) {
  size_t slash = path.find_last_of('/');
  if (slash == std::string_view::npos) return {};
  return std::string(path.substr(0, slash + 1));
}

std::string resolve_relative(std::string_view base_file, std::string_view ref) {
  if (!ref.empty() && ref[0] == '/') return std::string(ref);
  return parent_directory(base_file) + std::string(ref);
}

}  // namespace cgpipe
