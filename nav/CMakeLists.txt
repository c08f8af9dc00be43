# nav: pure navigation library (Eigen only; no I/O, no clocks, deterministic).
add_library(nav
  src/earth.cpp
  src/rotation.cpp
)
add_library(navgw::nav ALIAS nav)
target_include_directories(nav PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nav PUBLIC Eigen3::Eigen PRIVATE navgw::warnings)
