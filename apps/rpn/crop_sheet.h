#pragma once
// Image-crop observations (kitchen: N x 24 x 24 x 3) shown as a labelled contact sheet, for
// rpn render and rpn plan.

#include <string>
#include <vector>

#include "rpn/envs/env.h"
#include "rpn/symbolic/domain.h"
#include "rpn/viz/raster.h"

namespace rpn::cli {

inline bool is_crop_observation(const envs::Observation& obs) {
  return obs.shape.size() == 4 && obs.shape[3] == 3 && obs.shape[1] > 0 && obs.shape[2] > 0;
}

// The crops x4 under their objects' names, 6 columns.
inline Image contact_sheet(const envs::Observation& obs, const symbolic::Domain& d) {
  std::vector<std::string> names;
  for (int i = 0; i < static_cast<int>(obs.shape[0]); ++i) names.push_back(d.object(i).name);
  return viz::crop_sheet(obs.data.data(), static_cast<int>(obs.shape[0]),
                         static_cast<int>(obs.shape[1]), static_cast<int>(obs.shape[2]), names);
}

}  // namespace rpn::cli
