#pragma once
// HDF5 plumbing shared by the dataset writer and reader (internal to rpn_data): owned ids, the
// file and memory types of each element type, and the error-stack switch every entry point
// calls first.

#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <utility>

#include "rpn/data/dataset_schema.h"

namespace rpn::data {

// Switches HDF5's automatic error printing off (the error stack is per thread, so every entry
// point calls this before its first HDF5 call).
void quiet_hdf5();

// Chunk cache per dataset, writer and reader: a partially filled chunk stays cached between
// appends (each chunk is compressed once) and ascending range reads decompress each chunk once.
inline constexpr size_t kChunkCacheBytes = size_t{4} << 20;

// An owned HDF5 id, closed with the function matching its kind.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id_ = std::exchange(o.id_, -1);
    close_ = o.close_;
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && close_ != nullptr) close_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  hid_t release() { return std::exchange(id_, -1); }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// The schema dtype of each in-memory element type.
template <typename T>
constexpr Dtype dtype_of();
template <>
constexpr Dtype dtype_of<uint8_t>() {
  return Dtype::kU8;
}
template <>
constexpr Dtype dtype_of<int32_t>() {
  return Dtype::kI32;
}
template <>
constexpr Dtype dtype_of<int64_t>() {
  return Dtype::kI64;
}
template <>
constexpr Dtype dtype_of<uint64_t>() {
  return Dtype::kU64;
}
template <>
constexpr Dtype dtype_of<float>() {
  return Dtype::kF32;
}

// The file (little-endian) and native memory types of a schema dtype.
hid_t file_type(Dtype dtype);
hid_t mem_type(Dtype dtype);
template <typename T>
hid_t mem_type_of() {
  return mem_type(dtype_of<T>());
}

}  // namespace rpn::data
