# Planners backed by trained checkpoints. The networks run through the plain-C++ evaluator
# (fast_net.cc, image_net.cc) or models::Predictor, whose header is torch-free. The headers here
# are torch-free; learned_planners.cc reads checkpoints through models/checkpoint.h (torch).
rpn_add_library(rpn_planning_learned
  SOURCES fast_net.cc image_net.cc image_net_weights.cc kernels.cc learned_planners.cc
  DEPS rpn_planning rpn_models)
