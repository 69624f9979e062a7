target_sources(rotrax_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/bound.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/generator.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/profile.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/stop.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/window.cpp)
