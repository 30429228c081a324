<?xml version="1.0"?>
<!-- No CF area types: sphsweep's files use no area_type, so cfchecker (offline) needs none. An
     area_type in a file would then be reported as invalid. -->
<area_type_table>
   <version_number>0</version_number>
   <date>none</date>
</area_type_table>
