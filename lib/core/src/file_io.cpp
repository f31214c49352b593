#include "fruitmesh/core/file_io.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {

namespace {

// Files up to this size are read into memory instead of mapped. Mapping costs a system call
// each way and a page fault per few pages touched, more than reading a 100-500 KB view; a heap
// buffer the process reuses faults only once (the executables' memory policy keeps freed
// blocks up to 32 MiB, apps/process_memory). Larger files are mapped, so that no read
// allocates what the file merely claims.
constexpr std::size_t kMaxReadBytes = std::size_t{64} << 20;

}  // namespace

MappedFile::MappedFile(const std::filesystem::path& path) : path_(path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw_file_error(path, std::string("cannot open: ") + std::strerror(errno));
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
    ::close(fd);
    throw_file_error(path, "not a regular file");
  }
  size_ = static_cast<std::size_t>(info.st_size);
  if (size_ > 0 && size_ <= kMaxReadBytes) {
    try {
      owned_ = std::make_unique_for_overwrite<char[]>(size_);  // read() fills it: no zeroing
    } catch (...) {
      ::close(fd);
      throw;
    }
    std::size_t done = 0;
    while (done < size_) {
      const ssize_t n = ::read(fd, owned_.get() + done, size_ - done);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        const int error = errno;
        ::close(fd);
        throw_file_error(path, std::string("cannot read: ") + std::strerror(error));
      }
      if (n == 0) break;  // the file shrank since fstat: what is there is the file
      done += static_cast<std::size_t>(n);
    }
    size_ = done;
    data_ = owned_.get();
  } else if (size_ > 0) {
    void* mapped = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (mapped == MAP_FAILED) {
      const int error = errno;
      ::close(fd);
      throw_file_error(path, std::string("cannot map: ") + std::strerror(error));
    }
    data_ = static_cast<const char*>(mapped);
  }
  ::close(fd);
}

MappedFile::~MappedFile() {
  if (data_ && !owned_) ::munmap(const_cast<char*>(data_), size_);
}

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  std::string temp = (dir / ("." + path.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = ::mkstemp(temp.data());
  if (fd < 0) throw_file_error(path, std::string("cannot create: ") + std::strerror(errno));
  const auto fail = [&](const char* what) {
    const int error = errno;
    ::close(fd);
    ::unlink(temp.c_str());
    throw_file_error(path, std::string(what) + ": " + std::strerror(error));
  };
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write");
    }
    written += static_cast<std::size_t>(n);
  }
  // mkstemp creates 0600; a written result should have the usual permissions.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd, 0666 & ~mask) != 0) fail("cannot set permissions");
  if (::fsync(fd) != 0) fail("cannot flush");
  if (::close(fd) != 0) {
    ::unlink(temp.c_str());
    throw_file_error(path, "cannot close");
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    throw_file_error(path, std::string("cannot rename into place: ") + std::strerror(error));
  }
}

std::string lowercase_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::uint64_t fnv1a_hash(std::string_view bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;  // FNV-1a's offset basis and prime
  for (const char c : bytes) hash = (hash ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return hash;
}

std::uint64_t file_hash(const std::filesystem::path& path) {
  return fnv1a_hash(MappedFile(path).bytes());
}

}  // namespace fruitmesh
