<!-- avteleop: the RSI Ethernet configuration for org.avteleop.kuka.rsi (KR C4 / KR C5, RSI 3.x-5.x).
     Goes to C:\KRC\ROBOTER\Config\User\Common\SensorInterface\ on the controller; the ETHERNET
     object of the RSI context (avteleop_rsi.rsix) names it in its ConfigFile parameter.
     Set IP_NUMBER and PORT to the avteleop PC's address on the RSI network and the plugin's
     `port` (default 49152). SENTYPE must equal the plugin's `sen_type` (default "avteleop"). -->
<ROOT>
   <CONFIG>
      <IP_NUMBER>192.168.1.10</IP_NUMBER>
      <PORT>49152</PORT>
      <SENTYPE>avteleop</SENTYPE>
      <ONLYSEND>FALSE</ONLYSEND>
   </CONFIG>
   <!-- what the controller sends every interpolation cycle: the plugin needs AIPos and IPOC
        (IPOC is always sent); ASPos lets it see whether its last answer was applied; Delay is the
        controller's count of late answers, reported by the host when RSI stops -->
   <SEND>
      <ELEMENTS>
         <ELEMENT TAG="DEF_RIst" TYPE="DOUBLE" INDX="INTERNAL" />
         <ELEMENT TAG="DEF_AIPos" TYPE="DOUBLE" INDX="INTERNAL" />
         <ELEMENT TAG="DEF_ASPos" TYPE="DOUBLE" INDX="INTERNAL" />
         <ELEMENT TAG="DEF_Delay" TYPE="LONG" INDX="INTERNAL" />
      </ELEMENTS>
   </SEND>
   <!-- what the plugin answers: axis corrections A1..A6 (degrees, absolute from the position at
        RSI_ON) on the ETHERNET object's outputs 1..6 into AXISCORR, and Stop on output 7 into
        the STOP object. HOLDON keeps the last correction when an answer is late. -->
   <RECEIVE>
      <ELEMENTS>
         <ELEMENT TAG="AK.A1" TYPE="DOUBLE" INDX="1" HOLDON="1" />
         <ELEMENT TAG="AK.A2" TYPE="DOUBLE" INDX="2" HOLDON="1" />
         <ELEMENT TAG="AK.A3" TYPE="DOUBLE" INDX="3" HOLDON="1" />
         <ELEMENT TAG="AK.A4" TYPE="DOUBLE" INDX="4" HOLDON="1" />
         <ELEMENT TAG="AK.A5" TYPE="DOUBLE" INDX="5" HOLDON="1" />
         <ELEMENT TAG="AK.A6" TYPE="DOUBLE" INDX="6" HOLDON="1" />
         <ELEMENT TAG="Stop" TYPE="BOOL" INDX="7" HOLDON="0" />
      </ELEMENTS>
   </RECEIVE>
</ROOT>
