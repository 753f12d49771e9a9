~VERSION INFORMATION
 VERS.                          3.0 : CWLS LOG ASCII STANDARD -VERSION 3.0
 WRAP.                           NO : ONE LINE PER DEPTH STEP
 DLM .                        COMMA : DELIMITING CHARACTER
~WELL INFORMATION
#MNEM.UNIT             DATA                       DESCRIPTION
 STRT .M              0.0 : START DEPTH
 STOP .M            200.0 : STOP DEPTH
 STEP .M            100.0 : STEP
 NULL .           -999.25 : NULL VALUE
 WELL .          ANY WELL : WELL
~Survey_Parameter
 NREF .           GRID : North reference
~Survey_Definition
 MD   .M          : Measured Depth {F}
 INC  .deg        : Inclination {F}
 AZI  .deg        : Azimuth {F}
~Survey_Data | Survey_Definition
0.0,0.0,0.0
100.0,2.0,45.0
200.0,4.0,46.0
