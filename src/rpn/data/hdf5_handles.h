#pragma once
// HDF5 plumbing shared by the dataset writer and reader (internal to rpn_data): owned ids, the
// file and memory types of each element type, and the error-stack switch every entry point
// calls first.

#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <type_traits>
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
constexpr Dtype dtype_of() {
  if constexpr (std::is_same_v<T, uint8_t>) {
    return Dtype::kU8;
  } else if constexpr (std::is_same_v<T, int32_t>) {
    return Dtype::kI32;
  } else if constexpr (std::is_same_v<T, int64_t>) {
    return Dtype::kI64;
  } else if constexpr (std::is_same_v<T, uint64_t>) {
    return Dtype::kU64;
  } else {
    static_assert(std::is_same_v<T, float>, "no dataset dtype for this type");
    return Dtype::kF32;
  }
}

// The file (little-endian) and native memory types of a schema dtype.
struct H5TypeIds {
  hid_t file;
  hid_t mem;
};
H5TypeIds h5_types(Dtype dtype);
inline hid_t file_type(Dtype dtype) { return h5_types(dtype).file; }
inline hid_t mem_type(Dtype dtype) { return h5_types(dtype).mem; }
template <typename T>
hid_t mem_type_of() {
  return mem_type(dtype_of<T>());
}

}  // namespace rpn::data
