file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(shearfarm ${APP_SOURCES})
target_link_libraries(shearfarm PRIVATE shearfarm_sweep CLI11::CLI11 shearfarm_warnings)
set_target_properties(shearfarm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
