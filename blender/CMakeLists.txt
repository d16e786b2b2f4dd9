# blender/: the Blender add-on (overcast_blender), packed as the zip that Blender's
# Preferences > Add-ons > Install takes: build/blender/overcast_blender.zip, installed (component
# python, beside the module it uses) as share/overcast/blender/overcast_blender.zip.
set(addon_files overcast_blender/__init__.py overcast_blender/glb.py)
set(addon_zip ${PROJECT_BINARY_DIR}/blender/overcast_blender.zip)
list(TRANSFORM addon_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE addon_sources)
add_custom_command(OUTPUT ${addon_zip}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/blender
  COMMAND ${CMAKE_COMMAND} -E tar cf ${addon_zip} --format=zip ${addon_files}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${addon_sources}
  COMMENT "Packing the Blender add-on")
add_custom_target(overcast_blender_addon ALL DEPENDS ${addon_zip})
install(FILES ${addon_zip} DESTINATION ${CMAKE_INSTALL_DATADIR}/overcast/blender COMPONENT python)
