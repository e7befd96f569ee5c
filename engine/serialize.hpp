#pragma once
// Byte-exact binary serialisation of engine state for checkpoints (host byte order; the
// checkpoint container records the format version and a checksum).
#include <array>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

namespace shearfarm {

class Writer {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const char* p = reinterpret_cast<const char*>(&v);
    buf_.append(p, sizeof(T));
  }
  void vec3s(const std::vector<Eigen::Vector3d>& v) {
    pod<std::uint64_t>(v.size());
    for (const auto& x : v) { pod(x.x()); pod(x.y()); pod(x.z()); }
  }
  template <class T>
  void pods(const std::vector<T>& v) {
    pod<std::uint64_t>(v.size());
    if (!v.empty()) buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void str(const std::string& s) { pod<std::uint64_t>(s.size()); buf_ += s; }
  std::string& bytes() { return buf_; }

 private:
  std::string buf_;
};

class Reader {
 public:
  explicit Reader(const std::string& b) : b_(b) {}
  template <class T>
  T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  template <class T>
  void pod(T& v) { v = pod<T>(); }
  void vec3s(std::vector<Eigen::Vector3d>& v) {
    const auto n = count(24);
    v.resize(n);
    for (auto& x : v) { x.x() = pod<double>(); x.y() = pod<double>(); x.z() = pod<double>(); }
  }
  template <class T>
  void pods(std::vector<T>& v) {
    const auto n = count(sizeof(T));
    v.resize(n);
    if (n) { std::memcpy(v.data(), b_.data() + at_, n * sizeof(T)); at_ += n * sizeof(T); }
  }
  std::string str() {
    const auto n = count(1);
    std::string s = b_.substr(at_, n);
    at_ += n;
    return s;
  }
  bool done() const { return at_ == b_.size(); }

 private:
  std::uint64_t count(std::size_t elem) {
    const auto n = pod<std::uint64_t>();
    if (elem && n > (b_.size() - at_) / elem) throw std::runtime_error("checkpoint payload truncated or corrupt");
    return n;
  }
  void need(std::size_t k) const {
    if (b_.size() - at_ < k) throw std::runtime_error("checkpoint payload truncated or corrupt");
  }
  const std::string& b_;
  std::size_t at_ = 0;
};

}  // namespace shearfarm
