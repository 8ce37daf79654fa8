<?xml version="1.0" encoding="utf-8"?>
<!--
  GenICam description of gridscan-simcam: the registers of Aravis's ArvFakeCamera (addresses as in
  arvfakecamera.h, GigE Vision bootstrap strings below 0x100), named by the GenICam SFNC, and only
  the features gridscan-simcam serves: Mono8, Mono12 and Mono16; software trigger; exposure and
  gain as the simulated sensor applies them. The fake camera never fires on a trigger line, so
  TriggerSource is kept in a register of gridscan-simcam's own (0x310), and the simcam fires the
  fake camera for each pulse of its emulated trigger wire while Line0 is chosen.
-->
<RegisterDescription
    ModelName="simcam"
    VendorName="gridscan"
    ToolTip="gridscan simulated rig camera"
    StandardNameSpace="None"
    SchemaMajorVersion="1"
    SchemaMinorVersion="1"
    SchemaSubMinorVersion="0"
    MajorVersion="1"
    MinorVersion="0"
    SubMinorVersion="0"
    ProductGuid="5f0c6c1e-3b1a-4a8e-9d1c-7b2f0a8e6d01"
    VersionGuid="5f0c6c1e-3b1a-4a8e-9d1c-7b2f0a8e6d02"
    xmlns="http://www.genicam.org/GenApi/Version_1_1"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:schemaLocation="http://www.genicam.org/GenApi/Version_1_1 GenApiSchema_Version_1_1.xsd">

  <Category Name="Root" NameSpace="Standard">
    <pFeature>DeviceControl</pFeature>
    <pFeature>ImageFormatControl</pFeature>
    <pFeature>AcquisitionControl</pFeature>
    <pFeature>AnalogControl</pFeature>
    <pFeature>TransportLayerControl</pFeature>
  </Category>

  <!-- Device control: the GigE Vision bootstrap strings, which gridscan-simcam fills in. -->

  <Category Name="DeviceControl" NameSpace="Standard">
    <pFeature>DeviceVendorName</pFeature>
    <pFeature>DeviceModelName</pFeature>
    <pFeature>DeviceVersion</pFeature>
    <pFeature>DeviceManufacturerInfo</pFeature>
    <pFeature>DeviceSerialNumber</pFeature>
  </Category>

  <StringReg Name="DeviceVendorName" NameSpace="Standard">
    <Address>0x48</Address>
    <Length>32</Length>
    <AccessMode>RO</AccessMode>
    <pPort>Device</pPort>
  </StringReg>

  <StringReg Name="DeviceModelName" NameSpace="Standard">
    <Address>0x68</Address>
    <Length>32</Length>
    <AccessMode>RO</AccessMode>
    <pPort>Device</pPort>
  </StringReg>

  <StringReg Name="DeviceVersion" NameSpace="Standard">
    <Address>0x88</Address>
    <Length>32</Length>
    <AccessMode>RO</AccessMode>
    <pPort>Device</pPort>
  </StringReg>

  <StringReg Name="DeviceManufacturerInfo" NameSpace="Standard">
    <Address>0xa8</Address>
    <Length>48</Length>
    <AccessMode>RO</AccessMode>
    <pPort>Device</pPort>
  </StringReg>

  <StringReg Name="DeviceSerialNumber" NameSpace="Standard">
    <Address>0xd8</Address>
    <Length>16</Length>
    <AccessMode>RO</AccessMode>
    <pPort>Device</pPort>
  </StringReg>

  <!-- Image format control -->

  <Category Name="ImageFormatControl" NameSpace="Standard">
    <pFeature>SensorWidth</pFeature>
    <pFeature>SensorHeight</pFeature>
    <pFeature>Width</pFeature>
    <pFeature>Height</pFeature>
    <pFeature>OffsetX</pFeature>
    <pFeature>OffsetY</pFeature>
    <pFeature>PixelFormat</pFeature>
  </Category>

  <IntReg Name="SensorWidth" NameSpace="Standard">
    <Address>0x11c</Address>
    <Length>4</Length>
    <AccessMode>RO</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <IntReg Name="SensorHeight" NameSpace="Standard">
    <Address>0x118</Address>
    <Length>4</Length>
    <AccessMode>RO</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <Integer Name="Width" NameSpace="Standard">
    <pValue>WidthReg</pValue>
    <Min>1</Min>
    <pMax>WidthMax</pMax>
  </Integer>

  <IntSwissKnife Name="WidthMax" NameSpace="Custom">
    <pVariable Name="SENSOR">SensorWidth</pVariable>
    <pVariable Name="OFFSET">OffsetX</pVariable>
    <Formula>SENSOR - OFFSET</Formula>
  </IntSwissKnife>

  <IntReg Name="WidthReg" NameSpace="Custom">
    <Address>0x100</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <Integer Name="Height" NameSpace="Standard">
    <pValue>HeightReg</pValue>
    <Min>1</Min>
    <pMax>HeightMax</pMax>
  </Integer>

  <IntSwissKnife Name="HeightMax" NameSpace="Custom">
    <pVariable Name="SENSOR">SensorHeight</pVariable>
    <pVariable Name="OFFSET">OffsetY</pVariable>
    <Formula>SENSOR - OFFSET</Formula>
  </IntSwissKnife>

  <IntReg Name="HeightReg" NameSpace="Custom">
    <Address>0x104</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <Integer Name="OffsetX" NameSpace="Standard">
    <pValue>OffsetXReg</pValue>
    <Min>0</Min>
    <pMax>OffsetXMax</pMax>
  </Integer>

  <IntSwissKnife Name="OffsetXMax" NameSpace="Custom">
    <pVariable Name="SENSOR">SensorWidth</pVariable>
    <pVariable Name="SIZE">WidthReg</pVariable>
    <Formula>SENSOR - SIZE</Formula>
  </IntSwissKnife>

  <IntReg Name="OffsetXReg" NameSpace="Custom">
    <Address>0x130</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <Integer Name="OffsetY" NameSpace="Standard">
    <pValue>OffsetYReg</pValue>
    <Min>0</Min>
    <pMax>OffsetYMax</pMax>
  </Integer>

  <IntSwissKnife Name="OffsetYMax" NameSpace="Custom">
    <pVariable Name="SENSOR">SensorHeight</pVariable>
    <pVariable Name="SIZE">HeightReg</pVariable>
    <Formula>SENSOR - SIZE</Formula>
  </IntSwissKnife>

  <IntReg Name="OffsetYReg" NameSpace="Custom">
    <Address>0x134</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <!-- PFNC codes: Mono8 0x01080001, Mono12 0x01100005, Mono16 0x01100007. -->
  <Enumeration Name="PixelFormat" NameSpace="Standard">
    <EnumEntry Name="Mono8" NameSpace="Standard">
      <Value>17301505</Value>
    </EnumEntry>
    <EnumEntry Name="Mono12" NameSpace="Standard">
      <Value>17825797</Value>
    </EnumEntry>
    <EnumEntry Name="Mono16" NameSpace="Standard">
      <Value>17825799</Value>
    </EnumEntry>
    <pValue>PixelFormatReg</pValue>
  </Enumeration>

  <IntReg Name="PixelFormatReg" NameSpace="Custom">
    <Address>0x128</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <!-- Acquisition control -->

  <Category Name="AcquisitionControl" NameSpace="Standard">
    <pFeature>AcquisitionMode</pFeature>
    <pFeature>AcquisitionStart</pFeature>
    <pFeature>AcquisitionStop</pFeature>
    <pFeature>AcquisitionFrameRate</pFeature>
    <pFeature>TriggerSelector</pFeature>
    <pFeature>TriggerMode</pFeature>
    <pFeature>TriggerSource</pFeature>
    <pFeature>TriggerActivation</pFeature>
    <pFeature>TriggerSoftware</pFeature>
    <pFeature>ExposureTime</pFeature>
  </Category>

  <!-- The fake camera streams continuously whatever this says. -->
  <Enumeration Name="AcquisitionMode" NameSpace="Standard">
    <EnumEntry Name="Continuous" NameSpace="Standard">
      <Value>1</Value>
    </EnumEntry>
    <pValue>AcquisitionModeReg</pValue>
  </Enumeration>

  <IntReg Name="AcquisitionModeReg" NameSpace="Custom">
    <Address>0x12c</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <Command Name="AcquisitionStart" NameSpace="Standard">
    <pValue>AcquisitionReg</pValue>
    <CommandValue>1</CommandValue>
  </Command>

  <Command Name="AcquisitionStop" NameSpace="Standard">
    <pValue>AcquisitionReg</pValue>
    <CommandValue>0</CommandValue>
  </Command>

  <IntReg Name="AcquisitionReg" NameSpace="Custom">
    <Address>0x124</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <!-- Free-running rate; the register holds the frame period in microseconds. -->
  <Float Name="AcquisitionFrameRate" NameSpace="Standard">
    <pValue>AcquisitionFrameRateConv</pValue>
    <Min>0.1</Min>
    <Max>1000</Max>
    <Unit>Hz</Unit>
  </Float>

  <Converter Name="AcquisitionFrameRateConv" NameSpace="Custom">
    <FormulaTo>1000000 / FROM</FormulaTo>
    <FormulaFrom>1000000 / TO</FormulaFrom>
    <pValue>FramePeriodReg</pValue>
  </Converter>

  <IntReg Name="FramePeriodReg" NameSpace="Custom">
    <Address>0x138</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <Enumeration Name="TriggerSelector" NameSpace="Standard">
    <EnumEntry Name="FrameStart" NameSpace="Standard">
      <Value>0</Value>
    </EnumEntry>
    <pValue>TriggerSelectorValue</pValue>
  </Enumeration>

  <Integer Name="TriggerSelectorValue" NameSpace="Custom">
    <Value>0</Value>
  </Integer>

  <Enumeration Name="TriggerMode" NameSpace="Standard">
    <EnumEntry Name="Off" NameSpace="Standard">
      <Value>0</Value>
    </EnumEntry>
    <EnumEntry Name="On" NameSpace="Standard">
      <Value>1</Value>
    </EnumEntry>
    <pValue>TriggerModeReg</pValue>
  </Enumeration>

  <IntReg Name="TriggerModeReg" NameSpace="Custom">
    <Address>0x300</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <!-- Line0 is the emulated trigger wire of the simcam's projector. The choice lives at 0x310,
       which the fake camera does not read: its own TriggerSource register (0x304) stays at
       Software, and gridscan-simcam writes TriggerSoftware for each pulse on the wire. -->
  <Enumeration Name="TriggerSource" NameSpace="Standard">
    <EnumEntry Name="Line0" NameSpace="Standard">
      <Value>0</Value>
    </EnumEntry>
    <EnumEntry Name="Software" NameSpace="Standard">
      <Value>1</Value>
    </EnumEntry>
    <pValue>TriggerSourceReg</pValue>
  </Enumeration>

  <IntReg Name="TriggerSourceReg" NameSpace="Custom">
    <Address>0x310</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <Enumeration Name="TriggerActivation" NameSpace="Standard">
    <EnumEntry Name="RisingEdge" NameSpace="Standard">
      <Value>0</Value>
    </EnumEntry>
    <pValue>TriggerActivationReg</pValue>
  </Enumeration>

  <IntReg Name="TriggerActivationReg" NameSpace="Custom">
    <Address>0x308</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <Command Name="TriggerSoftware" NameSpace="Standard">
    <pValue>TriggerSoftwareReg</pValue>
    <CommandValue>1</CommandValue>
  </Command>

  <IntReg Name="TriggerSoftwareReg" NameSpace="Custom">
    <Address>0x30c</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <!-- Whole microseconds in the register, as the fake camera passes them to the renderer. -->
  <Float Name="ExposureTime" NameSpace="Standard">
    <pValue>ExposureTimeConv</pValue>
    <Min>10</Min>
    <Max>10000000</Max>
    <Unit>us</Unit>
  </Float>

  <Converter Name="ExposureTimeConv" NameSpace="Custom">
    <FormulaTo>FROM</FormulaTo>
    <FormulaFrom>TO</FormulaFrom>
    <pValue>ExposureTimeReg</pValue>
  </Converter>

  <IntReg Name="ExposureTimeReg" NameSpace="Custom">
    <Address>0x120</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <!-- Analog control: gain in whole dB. -->

  <Category Name="AnalogControl" NameSpace="Standard">
    <pFeature>Gain</pFeature>
  </Category>

  <Float Name="Gain" NameSpace="Standard">
    <pValue>GainConv</pValue>
    <Min>0</Min>
    <Max>10</Max>
    <Unit>dB</Unit>
  </Float>

  <Converter Name="GainConv" NameSpace="Custom">
    <FormulaTo>FROM</FormulaTo>
    <FormulaFrom>TO</FormulaFrom>
    <pValue>GainReg</pValue>
  </Converter>

  <IntReg Name="GainReg" NameSpace="Custom">
    <Address>0x110</Address>
    <Length>4</Length>
    <AccessMode>RW</AccessMode>
    <pPort>Device</pPort>
    <Sign>Unsigned</Sign>
    <Endianess>BigEndian</Endianess>
  </IntReg>

  <!-- Transport layer control -->

  <Category Name="TransportLayerControl" NameSpace="Standard">
    <pFeature>PayloadSize</pFeature>
  </Category>

  <IntSwissKnife Name="PayloadSize" NameSpace="Standard">
    <pVariable Name="WIDTH">Width</pVariable>
    <pVariable Name="HEIGHT">Height</pVariable>
    <pVariable Name="FORMAT">PixelFormat</pVariable>
    <Formula>WIDTH * HEIGHT * ((FORMAT >> 16) &amp; 0xFF) / 8</Formula>
  </IntSwissKnife>

  <!-- Aravis sets this while streaming; the fake camera has no locking to do. -->
  <Integer Name="TLParamsLocked" NameSpace="Standard">
    <Value>0</Value>
    <Min>0</Min>
    <Max>1</Max>
  </Integer>

  <Port Name="Device" NameSpace="Standard"/>

</RegisterDescription>
