# The rotrax command line (CLI11): convert, plan, check, run, plot.
add_executable(rotrax
  ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp
)
target_link_libraries(rotrax PRIVATE rotrax::core rotrax::config CLI11::CLI11)
install(TARGETS rotrax RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
