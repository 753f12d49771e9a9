# LAS format log file
#==================================================================
~Version information
VERS.   2.0:
WRAP.   YES:
#==================================================================
~WELL INFORMATION
#MNEM.UNIT      DATA             DESCRIPTION
#---- ------ --------------   -----------------------------
STRT .M      1.0668          :START DEPTH     
STOP .M      1.5240          :STOP DEPTH     
STEP .M      0.15240         :STEP        
NULL .       -999.25         :NULL VALUE
COMP .       Energy Corp                               :COMPANY
WELL .       Well 1                                    :WELL
UWI  .       1                                         :WELL
FLD  .       The Field                                 :FIELD
#==================================================================
~PARAMETER INFORMATION
#MNEM.UNIT    VALUE                      DESCRIPTION
#---- -----   --------------------       ------------------------
DREF .        KELLY BUSHING              :Drilling Measured From
RUN  .        1                          :Run Number
EREF .M       100.0                      :Elevation of Kelly Bushing
ENG  .        J. Bloggs                  :Engineer's Name
EREF .        KELLY BUSHING              :Log Measured From
#=======================================================================
~Curve
DEPT .m                   : DEPTH
CALI .in                  : Caliper
HCAL .in                  : HRCC Cal. Caliper
PEF .                     : Photoelectric Factor
DT .us/ft                 : DT
DTS .us/ft                : DTS
DPHI_SAN .m3/m3           : Density Porosity (matrix Sandstone)
#==================================================================
~Ascii
 1.0668000000 2.4438154697 4.3912849426 3.5864000320  -999.250000  -999.250000 0.1574800014
 1.2192000000 2.4438154697 4.3912849426 3.5864000320  -999.250000  -999.250000 0.1574800014
 1.3716000000 2.4438154697 4.3912849426 3.5864000320  -999.250000  -999.250000 0.1574800014
 1.5240000000 2.4438154697 4.3912849426 3.5864000320  -999.250000  -999.250000 0.1574800014
