#ifndef RL_SLAM_CORE_BYTE_STREAM_H_
#define RL_SLAM_CORE_BYTE_STREAM_H_

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

namespace rl_slam::core {

// Plain values appended as their bytes (the machine's byte order: the mapper's saved states move between
// little-endian machines, x86-64 and ARM alike).
class ByteWriter {
 public:
  template <typename T>
  void Put(const T& value) {
    static_assert(std::is_trivially_copyable<T>::value, "only plain values are written as bytes");
    PutBytes(&value, sizeof(T));
  }
  void PutBytes(const void* data, size_t size) { bytes_.append(static_cast<const char*>(data), size); }
  void PutString(const std::string& text) {
    Put<uint64_t>(text.size());
    PutBytes(text.data(), text.size());
  }
  std::string Release() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

// Reads what ByteWriter wrote, from bytes it does not own (they must outlive it); throws std::runtime_error
// instead of reading past the end.
class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : bytes_(bytes) {}

  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable<T>::value, "only plain values are read as bytes");
    T value;
    GetBytes(&value, sizeof(T));
    return value;
  }
  void GetBytes(void* data, size_t size) {
    if (size > Remaining()) throw std::runtime_error("truncated");
    std::memcpy(data, bytes_.data() + offset_, size);
    offset_ += size;
  }
  // A count of elements of `element_size` bytes that follow: one larger than what is left is damage, not a
  // reason to allocate.
  size_t GetCount(size_t element_size) {
    const uint64_t count = Get<uint64_t>();
    if (element_size > 0 && count > Remaining() / element_size) throw std::runtime_error("truncated");
    return static_cast<size_t>(count);
  }
  std::string GetString() {
    const size_t size = GetCount(1);
    std::string text(bytes_.data() + offset_, size);
    offset_ += size;
    return text;
  }
  size_t Remaining() const { return bytes_.size() - offset_; }

 private:
  std::string_view bytes_;
  size_t offset_ = 0;
};

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_BYTE_STREAM_H_
