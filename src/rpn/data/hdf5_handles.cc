#include "rpn/data/hdf5_handles.h"

namespace rpn::data {
namespace {

// No HDF5 cleanup at process exit, registered before the library's first use (every HDF5 call
// of rpn_data starts with quiet_hdf5(), defined here, so this initialiser is always linked in):
// after a failed H5Fclose (a full disk) HDF5 keeps the file's id with a half-closed file, and
// its exit-time cleanup closes that id again and crashes (SIGSEGV in H5F__close_cb). Our
// handles are each closed once by their owner, so the cleanup has nothing left to do
// (docs/decisions.md RL-6).
[[maybe_unused]] const bool kNoHdf5AtExit = H5dont_atexit() >= 0;

}  // namespace

void quiet_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

H5TypeIds h5_types(Dtype dtype) {
  switch (dtype) {
    case Dtype::kU8:
      return {H5T_STD_U8LE, H5T_NATIVE_UINT8};
    case Dtype::kI32:
      return {H5T_STD_I32LE, H5T_NATIVE_INT32};
    case Dtype::kI64:
      return {H5T_STD_I64LE, H5T_NATIVE_INT64};
    case Dtype::kU64:
      return {H5T_STD_U64LE, H5T_NATIVE_UINT64};
    case Dtype::kF32:
      return {H5T_IEEE_F32LE, H5T_NATIVE_FLOAT};
  }
  return {-1, -1};
}

}  // namespace rpn::data
