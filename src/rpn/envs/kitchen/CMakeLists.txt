# Kitchen 3D: the only module that links Bullet (float64), OMPL and EGL/OpenGL; none of them
# appears in its public headers.
rpn_add_library(rpn_envs_kitchen
  SOURCES geometry.cc objects.cc world.cc tasks.cc motion.cc renderer.cc crops.cc kitchen_env.cc
          kitchen_tasks.cc kitchen_rules.cc
  DEPS rpn_envs rpn_base
  PRIVATE_DEPS rpn::bullet rpn::ompl OpenGL::EGL OpenGL::OpenGL)
