file(GLOB ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(shearfarm_engine STATIC ${ENGINE_SOURCES})
target_include_directories(shearfarm_engine PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shearfarm_engine PUBLIC Eigen3::Eigen PRIVATE shearfarm_warnings)
# The pair loop calls log(); without errno it can be vectorised and inlined.
target_compile_options(shearfarm_engine PRIVATE -fno-math-errno)
