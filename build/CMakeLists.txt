# Builds binaries/linux64/Drillstring.so.  Configure with
#   cmake -S build -B _build/cmake -DFMI_HEADERS=<fmpy>/c-code -DPython3_EXECUTABLE=...
cmake_minimum_required(VERSION 3.16)
project(Drillstring C)

set(FMI_HEADERS "" CACHE PATH "directory with fmi2Functions.h (the installed fmpy's c-code/)")
set(FMU_DIR "${CMAKE_BINARY_DIR}/fmu" CACHE PATH "where the unzipped FMU tree is assembled")
if(NOT EXISTS "${FMI_HEADERS}/fmi2Functions.h")
  message(FATAL_ERROR "FMI_HEADERS=${FMI_HEADERS} holds no fmi2Functions.h")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(ROOT "${CMAKE_CURRENT_SOURCE_DIR}/..")
set(GEN "${CMAKE_BINARY_DIR}/generated")
file(GLOB VARIABLE_TABLES "${ROOT}/modelDescription/variables/*.csv")
add_custom_command(
  OUTPUT "${GEN}/modelDescription.xml" "${GEN}/variables.h" "${GEN}/variables.c"
  COMMAND Python3::Interpreter "${ROOT}/modelDescription/generate.py" "${GEN}"
  DEPENDS "${ROOT}/modelDescription/generate.py" "${ROOT}/modelDescription/types.csv" ${VARIABLE_TABLES}
  COMMENT "Generating modelDescription.xml and variables.[ch] from the variable table")

# SUNDIALS from Debian's libsundials-dev: the static (PIC) archives, so the FMU
# carries its solver and needs nothing beyond the C runtime.
foreach(lib cvode nvecserial sunlinsoldense sunlinsolband sunmatrixdense sunmatrixband sunnonlinsolnewton
            sunnonlinsolfixedpoint)
  find_library(SUNDIALS_${lib} NAMES libsundials_${lib}.a REQUIRED)
  list(APPEND SUNDIALS_STATIC "${SUNDIALS_${lib}}")
endforeach()
find_path(SUNDIALS_INCLUDE cvode/cvode.h REQUIRED)

file(GLOB_RECURSE FMU_SOURCES "${ROOT}/fmu-src/*.c")
add_library(Drillstring SHARED ${FMU_SOURCES} "${GEN}/variables.c")
target_include_directories(Drillstring PRIVATE "${ROOT}/fmu-src" "${GEN}" "${FMI_HEADERS}" "${SUNDIALS_INCLUDE}")
target_compile_options(Drillstring PRIVATE -std=c99 -Wall -Wextra -Werror -Wno-unused-parameter
                       -fvisibility=hidden -O2)
target_compile_definitions(Drillstring PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(Drillstring PRIVATE -Wl,--start-group ${SUNDIALS_STATIC} -Wl,--end-group m
                      -static-libgcc -Wl,--exclude-libs,ALL -Wl,--no-undefined)
set_target_properties(Drillstring PROPERTIES PREFIX "" OUTPUT_NAME "Drillstring"
                      LIBRARY_OUTPUT_DIRECTORY "${FMU_DIR}/binaries/linux64")
add_custom_command(TARGET Drillstring POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy "${GEN}/modelDescription.xml" "${FMU_DIR}/modelDescription.xml")
