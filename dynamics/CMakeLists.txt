foreach(model brachistochrone integrators bryson_denham van_der_pol hypersensitive)
  galileo_add_plugin(galileo_dynamics_${model} SOURCES classic/${model}.cpp)
  galileo_warnings(galileo_dynamics_${model})
endforeach()
galileo_add_plugin(galileo_dynamics_rigid_body SOURCES rigid_body/rigid_body.cpp)
galileo_warnings(galileo_dynamics_rigid_body)

# Legged robots: the robot model loader (MuJoCo reads MJCF and URDF) and the templated
# kinematics shared by the legged dynamics plugins, the controllers and the tests.
if(GALILEO_HAVE_MUJOCO)
  add_library(galileo_legged STATIC legged/robot_model.cpp legged/centroidal_model.cpp
              legged/terrain.cpp legged/gait.cpp)
  target_include_directories(galileo_legged PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(galileo_legged PUBLIC galileo_core Eigen3::Eigen PRIVATE mujoco::mujoco)
  set_target_properties(galileo_legged PROPERTIES POSITION_INDEPENDENT_CODE ON)
  galileo_warnings(galileo_legged)
  galileo_add_plugin(galileo_dynamics_centroidal
    SOURCES centroidal/centroidal.cpp centroidal/legged_terms.cpp centroidal/gait_schedule.cpp
            centroidal/single_rigid_body.cpp centroidal/contact_settings.cpp
    LINK galileo_legged)
  galileo_warnings(galileo_dynamics_centroidal)
else()
  message(WARNING "MuJoCo not found: the legged robot models and plugins are not built")
endif()
