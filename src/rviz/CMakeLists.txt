# laam_rviz: the RViz operator panel (rviz_plugins.xml). Only this target links Qt and needs moc.
add_library(laam_rviz cell_panel.cpp cell_panel.hpp)
set_target_properties(laam_rviz PROPERTIES AUTOMOC ON)
target_include_directories(laam_rviz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(laam_rviz PRIVATE
  ${PROJECT_SOURCE_DIR}/src ${catkin_INCLUDE_DIRS} ${rviz_INCLUDE_DIRS} ${CATKIN_DEVEL_PREFIX}/include)
# Qt's keywords clash with Boost.Signals / Python headers; the panel uses Q_SIGNALS / Q_SLOTS.
target_compile_definitions(laam_rviz PUBLIC QT_NO_KEYWORDS)
target_compile_options(laam_rviz PRIVATE ${LAAM_WARNINGS})
target_link_libraries(laam_rviz ${catkin_LIBRARIES} ${rviz_LIBRARIES} Qt5::Widgets)
add_dependencies(laam_rviz ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
install(TARGETS laam_rviz LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
