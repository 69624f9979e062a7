target_sources(rotrax_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/rotation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/slerp.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/euler.cpp)
