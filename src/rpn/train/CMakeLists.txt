# Training loop, losses, the flat Adam optimizer (docs/decisions.md T-17). Only built with
# RPN_WITH_TORCH.
rpn_add_library(rpn_train
  SOURCES flat_adam.cc losses.cc trainer.cc train_data.cc
  DEPS rpn_models)
