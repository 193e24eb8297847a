# Build-time script (cmake -P): lays out the source FMU and zips it.
#
#   cmake -DREPO=<repository root> -DEIGEN=<directory holding Eigen/> -DXML=<modelDescription.xml>
#         -DCORE_SOURCES=<a.cpp,b.cpp> -DGLUE_SOURCES=<c.cpp,...> -DTREE=<scratch directory>
#         -DOUT=<file.fmu> -DVERSION=<x.y.z> -P source_fmu.cmake
#
# sources/ holds the FMI glue (fmu/*.cpp, *.hpp), the core library (cpp/src, cpp/include), a copy
# of the Eigen headers (taken from the Eigen the build uses, never from this repository) and
# buildDescription.xml, which lists the files to compile as one C++17 shared library (FMI 2.0
# importers read the same list from <SourceFiles> in modelDescription.xml). Importers provide
# the FMI 2.0 headers, as the standard says.
foreach(var REPO EIGEN XML CORE_SOURCES GLUE_SOURCES TREE OUT VERSION)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "source_fmu.cmake: ${var} is not set")
  endif()
endforeach()

file(REMOVE_RECURSE "${TREE}")
file(MAKE_DIRECTORY "${TREE}/sources")
file(COPY "${XML}" DESTINATION "${TREE}")

# The core: its headers keep their include path (spinflight/...).
file(COPY "${REPO}/cpp/include/spinflight" DESTINATION "${TREE}/sources")
string(REPLACE "," ";" core_sources "${CORE_SOURCES}")
string(REPLACE "," ";" glue_sources "${GLUE_SOURCES}")
foreach(f ${core_sources})
  file(COPY "${REPO}/cpp/src/${f}" DESTINATION "${TREE}/sources")
endforeach()

# The FMU glue (the generator program is not part of the FMU).
file(GLOB glue_headers "${REPO}/fmu/*.hpp")
file(COPY ${glue_headers} DESTINATION "${TREE}/sources")
foreach(f ${glue_sources})
  file(COPY "${REPO}/fmu/${f}" DESTINATION "${TREE}/sources")
endforeach()

if(NOT EXISTS "${EIGEN}/Eigen/Core")
  message(FATAL_ERROR "source_fmu.cmake: no Eigen headers in ${EIGEN}")
endif()
file(COPY "${EIGEN}/Eigen" DESTINATION "${TREE}/sources")

set(files "")
foreach(f ${core_sources} ${glue_sources})
  string(APPEND files "      <SourceFile name=\"${f}\"/>\n")
endforeach()
file(WRITE "${TREE}/sources/buildDescription.xml"
"<?xml version=\"1.0\" encoding=\"UTF-8\"?>
<fmiBuildDescription fmiVersion=\"3.0\">
  <BuildConfiguration modelIdentifier=\"spinflight\"
    description=\"spinflight ${VERSION}: the FMI glue and the core library, C++17; Eigen 3.4 headers included (MPL-2.0)\">
    <SourceFileSet language=\"C++17\">
${files}      <PreprocessorDefinition name=\"SPINFLIGHT_VERSION\" value=\"&quot;${VERSION}&quot;\"/>
    </SourceFileSet>
  </BuildConfiguration>
</fmiBuildDescription>
")

file(REMOVE "${OUT}")
file(GLOB_RECURSE entries RELATIVE "${TREE}" "${TREE}/*")
list(SORT entries)
execute_process(
  COMMAND "${CMAKE_COMMAND}" -E tar cf "${OUT}" --format=zip ${entries}
  WORKING_DIRECTORY "${TREE}"
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "source_fmu.cmake: zipping ${OUT} failed")
endif()
