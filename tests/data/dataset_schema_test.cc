// The schema table (src/rpn/data/dataset_schema.h) drives both sides of the file codec: every
// column of a layout is written with the table's dtype and dims and nothing else is, every column
// and attribute is read back, and a file missing one gives the reader's one-line error naming it.

#include "rpn/data/dataset_schema.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include <set>
#include <type_traits>

#include "support/image_dataset.h"
#include "support/toy_env.h"
#include "rpn/data/dataset.h"
#include "rpn/data/recorder.h"
#include "test_util.h"

namespace rpn::data {
namespace {

Dataset toy_grid_dataset(int n) {
  testing::ToyDoorsEnv env(3);
  Dataset d;
  d.info = testing::toy_info_with_shape(
      env, {testing::ToyDoorsEnv::kObjects, testing::ToyDoorsEnv::kFeatures});
  for (int i = 0; i < n; ++i) {
    d.append(*record_demonstration(env, derive_seed(11, "demo", static_cast<uint64_t>(i)), i));
  }
  return d;
}

// Both layouts: dense rows (grid) and the crop table (images).
std::vector<Dataset> both_layouts() { return {toy_grid_dataset(4), testing::toy_image_dataset(3)}; }

// The names of the links of group `loc`, in name order.
std::vector<std::string> link_names(hid_t loc) {
  std::vector<std::string> out;
  H5G_info_t info;
  if (H5Gget_info(loc, &info) < 0) return out;
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    char name[256];
    H5Lget_name_by_idx(loc, ".", H5_INDEX_NAME, H5_ITER_INC, k, name, sizeof(name), H5P_DEFAULT);
    out.push_back(name);
  }
  return out;
}

// Every dataset path in the file ("episodes/seed", ...): the members of the root's groups.
std::set<std::string> dataset_paths(hid_t file) {
  std::set<std::string> out;
  for (const std::string& g : link_names(file)) {
    hid_t group = H5Gopen2(file, g.c_str(), H5P_DEFAULT);
    for (const std::string& x : link_names(group)) out.insert(g + "/" + x);
    H5Gclose(group);
  }
  return out;
}

H5T_class_t dtype_class(Dtype d) { return d == Dtype::kF32 ? H5T_FLOAT : H5T_INTEGER; }
bool dtype_signed(Dtype d) { return d == Dtype::kI32 || d == Dtype::kI64; }

TEST(DatasetSchema, TableIsInColumnIdOrderAndFieldsMatchDtypes) {
  ASSERT_EQ(columns().size(), kNumColumns);
  for (size_t k = 0; k < kNumColumns; ++k) {
    const ColumnSpec& c = columns()[k];
    EXPECT_EQ(index_of(c.id), k) << c.name;
    std::visit(
        [&](auto field) {
          using F = decltype(field);
          if constexpr (!std::is_same_v<F, std::monostate>) {
            using T = typename std::remove_reference_t<decltype(Dataset{}.*field)>::value_type;
            EXPECT_EQ(sizeof(T), dtype_bytes(c.dtype)) << c.name;
            EXPECT_EQ(std::is_signed_v<T>, dtype_signed(c.dtype)) << c.name;
          } else {
            EXPECT_EQ(c.layout, Layout::kCropTable) << c.name << " has no Dataset array";
          }
        },
        c.field);
    if (c.counts != ColumnId::kNone) {
      EXPECT_EQ(c.dtype, Dtype::kI64) << c.name;
    }
  }
}

// The writer creates exactly the layout's columns (plus extras), each with the table's dtype and
// dims; the reader gives back every Dataset array the table names.
TEST(DatasetSchema, EveryColumnIsWrittenWithItsDtypeAndDimsAndReadBack) {
  rpn::testing::TempDir tmp;
  for (const Dataset& d : both_layouts()) {
    const auto p = tmp / "d.h5";
    ASSERT_TRUE(write_dataset(p, d).ok());
    const bool crops = uses_crop_table(d.info);
    const DatasetSizes z = d.sizes();
    std::set<std::string> want;
    hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    for (const ColumnSpec& c : columns()) {
      if (!has_column(c, crops)) continue;
      const std::string path = column_path(c);
      want.insert(path);
      hid_t ds = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
      ASSERT_GE(ds, 0) << path;
      hid_t type = H5Dget_type(ds);
      EXPECT_EQ(H5Tget_size(type), dtype_bytes(c.dtype)) << path;
      EXPECT_EQ(H5Tget_class(type), dtype_class(c.dtype)) << path;
      hid_t space = H5Dget_space(ds);
      std::vector<hsize_t> dims(static_cast<size_t>(H5Sget_simple_extent_ndims(space)));
      H5Sget_simple_extent_dims(space, dims.data(), nullptr);
      std::vector<hsize_t> expect{static_cast<hsize_t>(row_count(c.rows, z))};
      for (int64_t x : row_shape(c.shape, d.info)) expect.push_back(static_cast<hsize_t>(x));
      EXPECT_EQ(dims, expect) << path;
      H5Sclose(space);
      H5Tclose(type);
      H5Dclose(ds);
    }
    for (const auto& x : d.extras)
      want.insert(std::string(group_name(Group::kExtras)) + "/" + x.name);
    EXPECT_EQ(dataset_paths(f), want);
    H5Fclose(f);

    auto back = read_dataset(p);
    ASSERT_TRUE(back.ok()) << back.error().message;
    for (const ColumnSpec& c : columns()) {
      std::visit(
          [&](auto field) {
            if constexpr (!std::is_same_v<decltype(field), std::monostate>) {
              EXPECT_EQ((*back).*field, d.*field) << c.name;
            }
          },
          c.field);
    }
    EXPECT_EQ(back->observation, d.observation);  // through the crop table for images
    EXPECT_EQ(content_hash(*back), content_hash(d));
  }
}

// Deletes `path` (a dataset, group or root attribute) from a copy of `good` and reads it.
std::string read_error_without(const std::filesystem::path& good, const std::filesystem::path& p,
                               const std::string& path, bool attribute) {
  std::filesystem::copy_file(good, p, std::filesystem::copy_options::overwrite_existing);
  hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  const herr_t st =
      attribute ? H5Adelete(f, path.c_str()) : H5Ldelete(f, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(st, 0) << path;
  H5Fclose(f);
  auto r = read_dataset(p);
  return r.ok() ? std::string("read ok") : r.error().message;
}

// Every column, group and attribute the table lists is required by the reader: without it the
// file is refused with one line naming the file and the missing object.
TEST(DatasetSchema, AFileMissingAColumnGroupOrAttributeNamesIt) {
  rpn::testing::TempDir tmp;
  for (const Dataset& d : both_layouts()) {
    const auto good = tmp / "good.h5";
    ASSERT_TRUE(write_dataset(good, d).ok());
    const bool crops = uses_crop_table(d.info);
    const auto p = tmp / "edited.h5";
    std::set<Group> groups;
    for (const ColumnSpec& c : columns()) {
      if (!has_column(c, crops)) continue;
      groups.insert(c.group);
      const std::string msg = read_error_without(good, p, column_path(c), false);
      EXPECT_EQ(msg, fmt::format("{}: no dataset '{}'", p.string(), c.name)) << column_path(c);
    }
    groups.insert(Group::kExtras);
    for (Group g : groups) {
      const std::string msg = read_error_without(good, p, group_name(g), false);
      EXPECT_EQ(msg, fmt::format("{}: no group '{}'", p.string(), group_name(g)));
    }
    std::vector<std::string> attributes;
    for (const InfoAttribute& a : info_attributes()) attributes.push_back(a.name);
    for (const SizeAttribute& a : size_attributes()) {
      if (a.layout != Layout::kCropTable || crops) attributes.push_back(a.name);
    }
    for (const std::string& a : attributes) {
      const std::string msg = read_error_without(good, p, a, true);
      EXPECT_EQ(msg, fmt::format("{}: no attribute '{}'", p.string(), a));
    }
  }
}

}  // namespace
}  // namespace rpn::data
