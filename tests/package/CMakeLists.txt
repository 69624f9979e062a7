# An outside project that uses rotrax, built two ways by check.sh: against an install
# (find_package with COMPONENTS) or, with -DROTRAX_SOURCE_DIR=..., as a subproject.
cmake_minimum_required(VERSION 3.25)
project(rotrax_consumer LANGUAGES CXX)
if(ROTRAX_SOURCE_DIR)
  set(ROTRAX_WITH_CAN OFF CACHE BOOL "")     # an embedder takes only the components it uses
  set(ROTRAX_WITH_MODBUS OFF CACHE BOOL "")
  set(_cxx_flags_before "${CMAKE_CXX_FLAGS}")
  add_subdirectory(${ROTRAX_SOURCE_DIR} rotrax EXCLUDE_FROM_ALL)
  include(${CMAKE_CURRENT_SOURCE_DIR}/embedded_checks.cmake)
else()
  find_package(rotrax 0.1 REQUIRED COMPONENTS core sim config)
  find_package(rotrax 0.1 REQUIRED COMPONENTS can modbus)
  add_executable(drivers drivers.cpp)  # the driver components' public API
  target_link_libraries(drivers PRIVATE rotrax::core rotrax::can rotrax::modbus)
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE rotrax::config rotrax::sim)
