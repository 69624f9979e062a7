# rotrax-sim-target: a subject on a figure of eight, sent as a target stream over UDP (issue 14 demo).
find_package(CLI11 REQUIRED)
add_executable(rotrax-sim-target ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(rotrax-sim-target PRIVATE CLI11::CLI11 rotrax_warnings)
