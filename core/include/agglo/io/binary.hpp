#pragma once
// Little binary encoder and a bounds-checked decoder for checkpoints: values are written in the
// machine's byte order (checkpoints are for resuming on the same kind of machine), vectors with
// their length first. Reading past the end is an InputError, never undefined behaviour.
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "agglo/base/aligned.hpp"
#include "agglo/base/errors.hpp"

namespace agglo::io {

class BinaryWriter {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* b = reinterpret_cast<const char*>(&value);
    bytes_.append(b, sizeof(T));
  }
  template <class T, class A>
  void put_vector(const std::vector<T, A>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    bytes_.append(s);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class BinaryReader {
 public:
  // `origin` names the data in errors (a file).
  BinaryReader(const std::string& bytes, std::string origin)
      : bytes_(bytes), origin_(std::move(origin)) {}

  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T value;
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  template <class T, class A>
  void get_vector(std::vector<T, A>& v, std::uint64_t max_size = UINT64_MAX) {
    const auto n = get<std::uint64_t>();
    if (n > max_size || n > (bytes_.size() - at_) / sizeof(T))
      throw InputError(origin_ + ": damaged (a record is longer than the data)");
    v.resize(n);
    if (n > 0)  // an empty vector's data() may be null, which memcpy must never get
      std::memcpy(v.data(), bytes_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s = bytes_.substr(at_, n);
    at_ += n;
    return s;
  }
  bool done() const { return at_ == bytes_.size(); }
  const std::string& origin() const { return origin_; }

 private:
  void need(std::uint64_t n) const {
    if (n > bytes_.size() - at_) throw InputError(origin_ + ": damaged (data ends too early)");
  }
  const std::string& bytes_;
  std::string origin_;
  std::size_t at_ = 0;
};

}  // namespace agglo::io
