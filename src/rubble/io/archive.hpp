#pragma once
/// \file
/// Checkpoint archives: one `serialize(Archive&)` per struct writes and reads it, so the two
/// directions cannot drift apart. `Writer` wraps a BinaryWriter, `Reader` a BinaryReader;
/// both offer the same calls:
///
///   ar(a, b, c)  / ar.value(x)   trivially copyable values, as their bytes
///   ar.vec(v)                    a vector of trivially copyable values: u64 count, the bytes
///   ar.str(s)                    a string: u64 length, the characters
///   ar.as<U>(x)                  x stored as a U (an enum or bool as a byte, size_t as u64)
///   ar.count(n)                  a u64 count: writes n; reading returns the stored one
///   ar.fail(why)                 reading: refuses the file ("<what>: why")
///
/// `Archive::reading` tells a serialize() which way it goes, for what only one side does:
/// validating what was read against the scenario (`if constexpr (Archive::reading)`), or
/// collecting what is written from other state. Structs with padding bytes are written field
/// by field, so padding never reaches the file; a vector of structs goes as raw bytes only
/// when the struct has none (checked with kNoPadding where it is used).
///
/// A const object is written through serialize() on a non-const reference (save wrappers
/// const_cast); a Writer never modifies what it is given.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "rubble/io/binary_io.hpp"

namespace rubble {

class Writer {
public:
  static constexpr bool reading = false;
  explicit Writer(BinaryWriter& w) : w_(w) {}
  template <class T> void value(const T& v) { w_.put(v); }
  template <class... T> void operator()(const T&... v) { (w_.put(v), ...); }
  template <class T> void vec(const std::vector<T>& v) { w_.put_vec(v); }
  void str(const std::string& s) { w_.put_str(s); }
  template <class U, class T> void as(const T& v) { w_.put(static_cast<U>(v)); }
  std::uint64_t count(std::uint64_t n) {
    w_.put(n);
    return n;
  }
  [[noreturn]] static void fail(const std::string& why) { throw std::logic_error("checkpoint writer: " + why); }

private:
  BinaryWriter& w_;
};

class Reader {
public:
  static constexpr bool reading = true;
  explicit Reader(BinaryReader& r) : r_(r) {}
  template <class T> void value(T& v) { v = r_.get<T>(); }
  template <class... T> void operator()(T&... v) { (value(v), ...); }
  template <class T> void vec(std::vector<T>& v) { v = r_.get_vec<T>(); }
  void str(std::string& s) { s = r_.get_str(); }
  template <class U, class T> void as(T& v) {
    if constexpr (std::is_same_v<T, bool>) v = r_.get<U>() != 0;
    else v = static_cast<T>(r_.get<U>());
  }
  std::uint64_t count(std::uint64_t /*ignored*/) { return r_.get<std::uint64_t>(); }
  [[noreturn]] void fail(const std::string& why) const { r_.fail(why); }
  [[nodiscard]] bool at_end() const { return r_.at_end(); }

private:
  BinaryReader& r_;
};

/// Whether T's size is the sum of the sizes of the fields listed (no padding bytes), for a
/// struct written as raw bytes: static_assert(kNoPadding<T, double, std::uint64_t, ...>).
template <class T, class... Fields> inline constexpr bool kNoPadding = sizeof(T) == (sizeof(Fields) + ... + 0);

} // namespace rubble
