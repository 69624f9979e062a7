# The simulated CiA 402 drive (library for in-process tests) and rotrax-sim-drive (real SocketCAN).
add_library(rotrax_sim_can_drive ${CMAKE_CURRENT_SOURCE_DIR}/sim_drive.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sim_drive_wire.cpp)
add_library(rotrax::sim_can_drive ALIAS rotrax_sim_can_drive)
target_include_directories(rotrax_sim_can_drive PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
find_package(CLI11 REQUIRED)
target_link_libraries(rotrax_sim_can_drive PUBLIC rotrax::can rotrax::sim PRIVATE rotrax_warnings)

add_executable(rotrax-sim-drive ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(rotrax-sim-drive PRIVATE rotrax_sim_can_drive CLI11::CLI11 rotrax_warnings)
