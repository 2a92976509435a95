foreach(model brachistochrone integrators bryson_denham van_der_pol hypersensitive)
  galileo_add_plugin(galileo_dynamics_${model} SOURCES classic/${model}.cpp)
  galileo_warnings(galileo_dynamics_${model})
endforeach()
galileo_add_plugin(galileo_dynamics_rigid_body SOURCES rigid_body/rigid_body.cpp)
galileo_warnings(galileo_dynamics_rigid_body)

# galileo::legged: the robot model loader (MuJoCo, private, reads MJCF and URDF), the
# templated kinematics, the centroidal model, terrain and the gait schedule as typed C++
# (headers galileo/legged/), shared by the legged plugin, programs of one's own and the tests.
if(GALILEO_HAVE_MUJOCO)
  add_library(galileo_legged SHARED legged/robot_model.cpp legged/centroidal_model.cpp
              legged/terrain.cpp legged/gait.cpp legged/gait_reader.cpp)
  add_library(galileo::legged ALIAS galileo_legged)
  target_include_directories(galileo_legged PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/legged/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(galileo_legged PUBLIC galileo_core Eigen3::Eigen PRIVATE mujoco::mujoco)
  target_compile_features(galileo_legged PUBLIC cxx_std_17)
  set_target_properties(galileo_legged PROPERTIES EXPORT_NAME legged VERSION ${PROJECT_VERSION})
  galileo_warnings(galileo_legged)
  install(TARGETS galileo_legged EXPORT galileoTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY legged/include/galileo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  galileo_add_plugin(galileo_dynamics_centroidal
    SOURCES legged/plugin/centroidal.cpp legged/plugin/legged_terms.cpp legged/plugin/gait_schedule.cpp
            legged/plugin/single_rigid_body.cpp legged/plugin/contact_settings.cpp
    LINK galileo_legged)
  galileo_warnings(galileo_dynamics_centroidal)
else()
  message(WARNING "MuJoCo not found: the legged robot models and plugins are not built")
endif()
