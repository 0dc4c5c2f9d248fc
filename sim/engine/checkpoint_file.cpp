#include "sim/engine/checkpoint_file.hpp"

#include <bit>
#include <cerrno>
#include <fcntl.h>
#include <fmt/format.h>
#include <fstream>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

namespace mm::sim {

namespace {

static_assert(std::endian::native == std::endian::little,
              "checkpoints are little-endian; this host would need byte swapping");

constexpr char kMagic[8] = {'M', 'M', 'C', 'H', 'K', 'P', 'T', '\n'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeaderBytes = 32;

std::size_t element_size(FieldType t) {
  switch (t) {
    case FieldType::i64: case FieldType::u64: case FieldType::f64: return 8;
    case FieldType::u32: return 4;
    case FieldType::u8: return 1;
  }
  return 0;
}

[[noreturn]] void system_error(const std::filesystem::path& p, const std::string& what) {
  throw std::runtime_error(fmt::format("{}: {} ({})", p.string(), what, std::strerror(errno)));
}

void write_all(int fd, const char* data, std::size_t n, const std::filesystem::path& p) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      system_error(p, "cannot write the checkpoint");
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
}

template <class T> void append_bytes(std::vector<char>& out, const T& v) {
  const char* b = reinterpret_cast<const char*>(&v);
  out.insert(out.end(), b, b + sizeof(T));
}

}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t bytes, std::uint64_t seed) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = seed;
  for (std::size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

constexpr std::size_t kBufferBytes = 1 << 20;

CheckpointWriter::CheckpointWriter(const std::filesystem::path& file)
    : file_(file), dir_(file.parent_path().empty() ? "." : file.parent_path()),
      tmp_(dir_ / "checkpoint.tmp"), checksum_(fnv1a64(nullptr, 0)) {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) system_error(tmp_, "cannot create");
  buffer_.reserve(kBufferBytes);
  const char no_header[kHeaderBytes] = {};  // no magic until commit: never a valid checkpoint
  write_all(fd_, no_header, kHeaderBytes, tmp_);
}

CheckpointWriter::~CheckpointWriter() {
  if (fd_ < 0) return;  // committed
  ::close(fd_);
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
}

void CheckpointWriter::append(const void* data, std::size_t bytes) {
  checksum_ = fnv1a64(data, bytes, checksum_);
  payload_bytes_ += bytes;
  const char* b = static_cast<const char*>(data);
  if (buffer_.size() + bytes > kBufferBytes) flush_buffer();
  if (bytes >= kBufferBytes) write_all(fd_, b, bytes, tmp_);  // a large array goes straight out
  else buffer_.insert(buffer_.end(), b, b + bytes);
}

void CheckpointWriter::flush_buffer() {
  write_all(fd_, buffer_.data(), buffer_.size(), tmp_);
  buffer_.clear();
}

void CheckpointWriter::put_raw(const std::string& name, FieldType type, std::uint64_t count,
                               const void* data, std::size_t size) {
  const auto name_bytes = static_cast<std::uint16_t>(name.size());
  append(&name_bytes, sizeof name_bytes);
  append(name.data(), name.size());
  append(&type, sizeof type);
  append(&count, sizeof count);
  if (count) append(data, count * size);
}

void CheckpointWriter::commit() {
  std::vector<char> header;
  header.insert(header.end(), kMagic, kMagic + 8);
  append_bytes(header, kVersion);
  append_bytes(header, static_cast<std::uint32_t>(kHeaderBytes));
  append_bytes(header, static_cast<std::uint64_t>(payload_bytes_));
  append_bytes(header, checksum_);
  flush_buffer();
  for (std::size_t done = 0; done < header.size();) {
    const ssize_t w = ::pwrite(fd_, header.data() + done, header.size() - done, static_cast<off_t>(done));
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) system_error(tmp_, "cannot write the checkpoint header");
    done += static_cast<std::size_t>(w);
  }
  if (::fsync(fd_) != 0) system_error(tmp_, "fsync failed");
  const int fd = fd_;
  fd_ = -1;  // closed below whatever happens; the destructor must not close it again
  if (::close(fd) != 0) system_error(tmp_, "close failed");
  if (std::rename(tmp_.c_str(), file_.c_str()) != 0) system_error(file_, "cannot rename checkpoint.tmp to");
  // The rename itself is durable only once the folder is synced.
  const int dfd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) system_error(dir_, "cannot open the folder to sync it");
  const int rc = ::fsync(dfd);
  ::close(dfd);
  if (rc != 0) system_error(dir_, "fsync of the folder failed");
}

void CheckpointReader::fail(const std::string& what) const {
  throw std::runtime_error(fmt::format("{}: {}", path_, what));
}

CheckpointReader::CheckpointReader(const std::filesystem::path& file) : path_(file.string()) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail("cannot open the checkpoint");
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  if (ec) fail("cannot read the checkpoint's size");
  if (size < kHeaderBytes)
    fail(fmt::format("truncated checkpoint ({} bytes, shorter than its {}-byte header)", size, kHeaderBytes));
  char header[kHeaderBytes];
  in.read(header, kHeaderBytes);
  if (!in) fail("cannot read the checkpoint header");
  if (std::memcmp(header, kMagic, 8) != 0) fail("not a micromacro checkpoint (no MMCHKPT magic)");
  std::uint32_t version = 0, header_bytes = 0;
  std::uint64_t payload = 0, checksum = 0;
  std::memcpy(&version, header + 8, 4);
  std::memcpy(&header_bytes, header + 12, 4);
  std::memcpy(&payload, header + 16, 8);
  std::memcpy(&checksum, header + 24, 8);
  if (version != kVersion)
    fail(fmt::format("checkpoint format version {}; this micromacro reads version {}", version, kVersion));
  // a header of the right version but another size is damage, not a newer format
  if (header_bytes != kHeaderBytes)
    fail(fmt::format("corrupt checkpoint header (it gives its size as {} bytes, version {}'s is {})", header_bytes,
                     version, kHeaderBytes));
  const std::uint64_t have = size - kHeaderBytes;
  if (have < payload)
    fail(fmt::format("truncated checkpoint ({} of {} payload bytes)", have, payload));
  if (have > payload)
    fail(fmt::format("corrupt checkpoint ({} bytes after the payload)", have - payload));
  bytes_.resize(payload);
  in.read(bytes_.data(), static_cast<std::streamsize>(payload));
  if (!in) fail("cannot read the checkpoint payload");
  const std::uint64_t got = fnv1a64(bytes_.data(), bytes_.size());
  if (got != checksum)
    fail(fmt::format("corrupt checkpoint (payload checksum {:016x}, the header says {:016x})", got, checksum));

  // Fields, each: u16 name length, name, u8 type, u64 count, count elements.
  std::size_t at = 0;
  auto need = [&](std::uint64_t n) {
    if (n > bytes_.size() - at)
      fail(fmt::format("corrupt checkpoint (field at payload byte {} runs past the end)", at));
  };
  while (at < bytes_.size()) {
    std::uint16_t name_len = 0;
    need(2);
    std::memcpy(&name_len, bytes_.data() + at, 2);
    at += 2;
    need(name_len + 9ull);
    std::string name(bytes_.data() + at, name_len);
    at += name_len;
    const auto type = static_cast<FieldType>(static_cast<std::uint8_t>(bytes_[at]));
    at += 1;
    std::uint64_t count = 0;
    std::memcpy(&count, bytes_.data() + at, 8);
    at += 8;
    const std::size_t es = element_size(type);
    if (es == 0) fail(fmt::format("corrupt checkpoint (field `{}` has unknown type {})", name, int(type)));
    if (count > (bytes_.size() - at) / es) need(bytes_.size() - at + 1);
    fields_[name] = Field{type, count, bytes_.data() + at};
    at += count * es;
  }
}

const CheckpointReader::Field& CheckpointReader::field(const std::string& name, FieldType type) const {
  const auto it = fields_.find(name);
  if (it == fields_.end()) fail(fmt::format("checkpoint has no field `{}`", name));
  if (it->second.type != type)
    fail(fmt::format("checkpoint field `{}` has type {}, expected {}", name, int(it->second.type), int(type)));
  return it->second;
}

void CheckpointReader::wrong_length(const std::string& name, std::size_t got, std::size_t want) const {
  fail(fmt::format("checkpoint field `{}` has {} elements, expected {}", name, got, want));
}

}  // namespace mm::sim
