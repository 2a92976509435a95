foreach(model brachistochrone integrators bryson_denham van_der_pol hypersensitive
              spherical_pendulum)
  galileo_add_plugin(galileo_dynamics_${model} SOURCES classic/${model}.cpp)
  galileo_warnings(galileo_dynamics_${model})
endforeach()
galileo_add_plugin(galileo_dynamics_rigid_body SOURCES rigid_body/rigid_body.cpp)
galileo_warnings(galileo_dynamics_rigid_body)

# galileo::legged: the robot model loader (MuJoCo, private, reads MJCF and URDF), the
# templated kinematics, the centroidal model, terrain and the gait schedule as typed C++
# (headers galileo/legged/), shared by the legged plugin, programs of one's own and the tests.
if(GALILEO_HAVE_MUJOCO)
  galileo_library(legged INCLUDE legged/include
                  SOURCES legged/robot_model.cpp legged/robot_check.cpp legged/centroidal_model.cpp
                          legged/terrain.cpp
                          legged/gait.cpp legged/gait_reader.cpp
                  PUBLIC galileo_core Eigen3::Eigen PRIVATE mujoco::mujoco)
  galileo_add_plugin(galileo_dynamics_centroidal
    SOURCES legged/plugin/centroidal.cpp legged/plugin/legged_terms.cpp legged/plugin/gait_schedule.cpp
            legged/plugin/single_rigid_body.cpp legged/plugin/contact_settings.cpp
    LINK galileo_legged)
  galileo_warnings(galileo_dynamics_centroidal)
else()
  message(WARNING "MuJoCo not found: the legged robot models and plugins are not built")
endif()
