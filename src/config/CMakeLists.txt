# rotrax::config: YAML job files. yaml-cpp is private: no public header mentions it.
find_package(yaml-cpp REQUIRED)
add_library(rotrax_config)
add_library(rotrax::config ALIAS rotrax_config)
set_target_properties(rotrax_config PROPERTIES EXPORT_NAME config)
target_sources(rotrax_config PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/backend_registry.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/backend_sim.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/controller_section.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/yaml_util.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/job.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/trajectory_section.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/mount_section.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/online_section.cpp
)
target_link_libraries(rotrax_config PUBLIC rotrax::core PRIVATE yaml-cpp rotrax::sim $<BUILD_INTERFACE:rotrax_warnings>)
if(ROTRAX_WITH_CAN)
  target_link_libraries(rotrax_config PRIVATE rotrax::can)
  target_sources(rotrax_config PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/backend_can.cpp)
  target_compile_definitions(rotrax_config PRIVATE ROTRAX_WITH_CAN=1)
endif()
if(ROTRAX_WITH_MODBUS)
  target_link_libraries(rotrax_config PRIVATE rotrax::modbus)
  target_sources(rotrax_config PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/backend_modbus.cpp)
  target_compile_definitions(rotrax_config PRIVATE ROTRAX_WITH_MODBUS=1)
endif()
