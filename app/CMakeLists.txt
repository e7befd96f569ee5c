file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(shearfarm ${APP_SOURCES})
target_link_libraries(shearfarm PRIVATE shearfarm_sweep CLI11::CLI11 shearfarm_warnings)
set_target_properties(shearfarm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Installed, the binary finds its data (app/data_files.cpp) by this path from its own directory,
# whatever the prefix; in the build directory it reads the source tree.
include(GNUInstallDirs)
set(SHEARFARM_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/shearfarm)
file(RELATIVE_PATH SHEARFARM_DATA_FROM_BINARY /prefix/${CMAKE_INSTALL_BINDIR} /prefix/${SHEARFARM_INSTALL_DATADIR})
target_compile_definitions(shearfarm PRIVATE
  SHEARFARM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SHEARFARM_BUILD_DIR="${CMAKE_BINARY_DIR}"
  SHEARFARM_DATA_FROM_BINARY="${SHEARFARM_DATA_FROM_BINARY}")

install(TARGETS shearfarm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The report generator as the source tree lays it out (reports/ next to schema/, which it reads);
# reports/paper/ is the paper grid's committed report, an output, not part of the generator.
install(DIRECTORY ${CMAKE_SOURCE_DIR}/reports/ DESTINATION ${SHEARFARM_INSTALL_DATADIR}/reports
  PATTERN __pycache__ EXCLUDE
  PATTERN tests EXCLUDE
  REGEX "/reports/paper$" EXCLUDE)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/schema/ DESTINATION ${SHEARFARM_INSTALL_DATADIR}/schema
  FILES_MATCHING PATTERN "*.sql")
install(DIRECTORY ${CMAKE_SOURCE_DIR}/sweep/grids/ DESTINATION ${SHEARFARM_INSTALL_DATADIR}/grids
  FILES_MATCHING PATTERN "*.toml")
install(FILES ${CMAKE_SOURCE_DIR}/docs/parameters.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
