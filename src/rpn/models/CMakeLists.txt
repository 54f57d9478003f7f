# libtorch networks, batching, checkpoints and batch-1 inference (docs/decisions.md T-9, T-2). Only
# built with RPN_WITH_TORCH.
rpn_add_library(rpn_models
  SOURCES model_config.cc modules.cc batch.cc checkpoint.cc predictor.cc
  DEPS rpn_symbolic rpn_data ${TORCH_LIBRARIES})
