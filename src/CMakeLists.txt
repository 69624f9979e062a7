# rotrax::core: orientation math, planner, sampler, control loop, HAL interface.
# Public dependency: Eigen. No YAML here (that is rotrax::config).
add_library(rotrax_core)
add_library(rotrax::core ALIAS rotrax_core)
set_target_properties(rotrax_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)
target_include_directories(rotrax_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rotrax_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE $<BUILD_INTERFACE:rotrax_warnings>)
target_compile_features(rotrax_core PUBLIC cxx_std_20)

add_subdirectory(math)
add_subdirectory(plan)
add_subdirectory(control)
add_subdirectory(io)
add_subdirectory(online)
add_subdirectory(stream)

install(TARGETS rotrax_core EXPORT rotraxTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# rotrax::config: the job file (YAML) -> plan request, mount, controller and backend factory.
# The only place yaml-cpp is used (private). Defined in src/config/CMakeLists.txt after the
# drivers, because it composes them (see the top-level CMakeLists.txt).
