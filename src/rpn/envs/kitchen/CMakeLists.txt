# Kitchen 3D: the only module that links Bullet (float64), OMPL and EGL/OpenGL; none of them
# appears in its public headers.
rpn_add_library(rpn_envs_kitchen
  SOURCES geometry.cc objects.cc collision_world.cc task_spec.cc motion.cc renderer.cc crops.cc state.cc
          scene_sampler.cc controller.cc kitchen_env.cc
          task_registration.cc kitchen_rules.cc
  DEPS rpn_envs rpn_base
  PRIVATE_DEPS rpn::bullet rpn::ompl OpenGL::EGL OpenGL::OpenGL)
