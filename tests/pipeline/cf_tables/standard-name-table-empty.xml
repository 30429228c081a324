<?xml version="1.0"?>
<!-- No CF standard names: sphsweep's files use no standard_name (io/dataset.py says why not on
     time), so cfchecker (offline) needs none. A standard_name in a file would then be reported
     as invalid: add its <entry> from the CF standard name table here, unchanged. -->
<standard_name_table>
   <version_number>0</version_number>
   <last_modified>none</last_modified>
</standard_name_table>
