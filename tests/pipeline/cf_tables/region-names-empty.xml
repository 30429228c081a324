<?xml version="1.0"?>
<!-- No CF standardized region names: sphsweep's files use none, so cfchecker (offline) needs none.
     A region name in a file would then be reported as invalid. -->
<standardized_region_list>
   <version_number>0</version_number>
   <date>none</date>
</standardized_region_list>
