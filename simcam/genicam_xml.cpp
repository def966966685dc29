#include "simcam/genicam_xml.h"

#include <arv.h>

#include <cstdio>
#include <sstream>

#include "simcam/register_map.h"

namespace pickcell::simcam {
namespace {

std::string hex(uint32_t v) {
    char b[16];
    std::snprintf(b, sizeof b, "0x%x", v);
    return b;
}

// A big-endian register node of the given kind (IntReg, FloatReg, StringReg).
std::string reg(const char* kind, const std::string& name, uint32_t address, int length,
                const char* access, const std::string& extra = "") {
    std::ostringstream s;
    s << "<" << kind << " Name=\"" << name << "\" NameSpace=\"Custom\">"
      << "<Address>" << hex(address) << "</Address>" << extra << "<Length>" << length
      << "</Length><AccessMode>" << access << "</AccessMode><pPort>Device</pPort>";
    if (std::string(kind) == "IntReg") s << "<Sign>Unsigned</Sign>";
    if (std::string(kind) != "StringReg") s << "<Endianess>BigEndian</Endianess>";
    s << "</" << kind << ">\n";
    return s.str();
}

std::string standard(std::string node) {  // SFNC names live in the Standard name space
    const auto at = node.find("NameSpace=\"Custom\"");
    if (at != std::string::npos) node.replace(at, 18, "NameSpace=\"Standard\"");
    return node;
}

std::string integer(const std::string& name, const std::string& value_node,
                    const std::string& bounds = "") {
    return "<Integer Name=\"" + name + "\" NameSpace=\"Standard\"><pValue>" + value_node +
           "</pValue>" + bounds + "</Integer>\n";
}

std::string enumeration(const std::string& name,
                        std::initializer_list<std::pair<const char*, uint32_t>> entries,
                        const std::string& value_node) {
    std::ostringstream s;
    s << "<Enumeration Name=\"" << name << "\" NameSpace=\"Standard\">";
    for (const auto& [entry, value] : entries)
        s << "<EnumEntry Name=\"" << entry << "\"><Value>" << value << "</Value></EnumEntry>";
    s << "<pValue>" << value_node << "</pValue></Enumeration>\n";
    return s.str();
}

std::string command(const std::string& name, const std::string& reg_node, int value) {
    return "<Command Name=\"" + name + "\" NameSpace=\"Standard\"><pValue>" + reg_node +
           "</pValue><CommandValue>" + std::to_string(value) + "</CommandValue></Command>\n";
}

std::string category(const std::string& name, std::initializer_list<const char*> features) {
    std::string s = "<Category Name=\"" + name + "\" NameSpace=\"Standard\">";
    for (const char* f : features) s += std::string("<pFeature>") + f + "</pFeature>";
    return s + "</Category>\n";
}

}  // namespace

std::string genicamXml(bool offer_coord3d) {
    const std::string by_selector = "<pIndex Offset=\"8\">Scan3dCoordinateSelectorReg</pIndex>";
    std::ostringstream x;
    x << R"(<?xml version="1.0" encoding="utf-8"?>
<RegisterDescription ModelName="SimRanger3" VendorName="pickcell" StandardNameSpace="None"
 SchemaMajorVersion="1" SchemaMinorVersion="0" SchemaSubMinorVersion="1" MajorVersion="1"
 MinorVersion="0" SubMinorVersion="0" ToolTip="pickcell simulated profile camera"
 ProductGuid="0" VersionGuid="0" xmlns="http://www.genicam.org/GenApi/Version_1_0"
 xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
 xsi:schemaLocation="http://www.genicam.org/GenApi/Version_1_0 GenApiSchema.xsd">
)";
    x << category("Root",
                  {"DeviceControl", "ImageFormatControl", "Scan3dControl", "AcquisitionControl",
                   "EncoderControl", "BlockInfoControl", "TransportLayerControl"});

    x << category("DeviceControl", {"DeviceVendorName", "DeviceModelName", "DeviceVersion",
                                    "DeviceSerialNumber", "DeviceFirmwareVersion"});
    x << standard(reg("StringReg", "DeviceVendorName", kRegVendorName, 32, "RO"));
    x << standard(reg("StringReg", "DeviceModelName", kRegModelName, 32, "RO"));
    x << standard(reg("StringReg", "DeviceVersion", kRegDeviceVersion, 32, "RO"));
    x << standard(reg("StringReg", "DeviceSerialNumber", kRegSerialNumber, 16, "RO"));
    x << standard(reg("StringReg", "DeviceFirmwareVersion", kRegFirmwareVersion, 32, "RO"));

    x << category("ImageFormatControl", {"SensorWidth", "SensorHeight", "Width", "Height",
                                         "OffsetX", "OffsetY", "PixelFormat"});
    x << integer("SensorWidth", "SensorWidthReg");
    x << reg("IntReg", "SensorWidthReg", ARV_FAKE_CAMERA_REGISTER_SENSOR_WIDTH, 4, "RO");
    // SensorHeight bounds Height: the most profiles per block the block-info ring can hold.
    x << integer("SensorHeight", "SensorHeightReg");
    x << reg("IntReg", "SensorHeightReg", ARV_FAKE_CAMERA_REGISTER_SENSOR_HEIGHT, 4, "RO");
    x << integer("Width", "WidthReg", "<Min>1</Min><pMax>SensorWidth</pMax><Inc>1</Inc>");
    x << reg("IntReg", "WidthReg", ARV_FAKE_CAMERA_REGISTER_WIDTH, 4, "RW");
    x << integer("Height", "HeightReg", "<Min>1</Min><pMax>SensorHeight</pMax><Inc>1</Inc>");
    x << reg("IntReg", "HeightReg", ARV_FAKE_CAMERA_REGISTER_HEIGHT, 4, "RW");
    x << "<IntSwissKnife Name=\"OffsetXMax\" NameSpace=\"Custom\">"
         "<pVariable Name=\"SW\">SensorWidth</pVariable><pVariable Name=\"W\">Width</pVariable>"
         "<Formula>SW - W</Formula></IntSwissKnife>\n";
    x << integer("OffsetX", "OffsetXReg", "<Min>0</Min><pMax>OffsetXMax</pMax><Inc>1</Inc>");
    x << reg("IntReg", "OffsetXReg", ARV_FAKE_CAMERA_REGISTER_X_OFFSET, 4, "RW");
    x << integer("OffsetY", "OffsetYReg", "<Min>0</Min><Max>0</Max>");
    x << reg("IntReg", "OffsetYReg", ARV_FAKE_CAMERA_REGISTER_Y_OFFSET, 4, "RW");
    if (offer_coord3d) {
        x << enumeration("PixelFormat", {{"Coord3D_C16", kPixelFormatCoord3dC16}},
                         "PixelFormatReg");
    } else {
        x << enumeration("PixelFormat", {{"Mono16", kPixelFormatMono16}}, "PixelFormatReg");
    }
    x << reg("IntReg", "PixelFormatReg", ARV_FAKE_CAMERA_REGISTER_PIXEL_FORMAT, 4, "RW");

    x << category("Scan3dControl",
                  {"Scan3dDistanceUnit", "Scan3dCoordinateSelector", "Scan3dCoordinateScale",
                   "Scan3dCoordinateOffset", "Scan3dInvalidDataFlag", "Scan3dInvalidDataValue"});
    x << enumeration("Scan3dDistanceUnit", {{"Millimeter", 0}}, "Scan3dDistanceUnitReg");
    x << reg("IntReg", "Scan3dDistanceUnitReg", kRegScan3dDistanceUnit, 4, "RO");
    x << enumeration("Scan3dCoordinateSelector",
                     {{"CoordinateA", 0}, {"CoordinateB", 1}, {"CoordinateC", 2}},
                     "Scan3dCoordinateSelectorReg");
    x << reg("IntReg", "Scan3dCoordinateSelectorReg", kRegScan3dSelector, 4, "RW");
    x << standard(reg("FloatReg", "Scan3dCoordinateScale", kRegScan3dScale, 8, "RO", by_selector));
    x << standard(
        reg("FloatReg", "Scan3dCoordinateOffset", kRegScan3dOffset, 8, "RO", by_selector));
    x << "<Boolean Name=\"Scan3dInvalidDataFlag\" NameSpace=\"Standard\"><pValue>"
         "Scan3dInvalidDataFlagReg</pValue><OnValue>1</OnValue><OffValue>0</OffValue>"
         "</Boolean>\n";
    x << reg("IntReg", "Scan3dInvalidDataFlagReg", kRegScan3dInvalidFlag, 4, "RO");
    x << standard(
        reg("FloatReg", "Scan3dInvalidDataValue", kRegScan3dInvalidValue, 8, "RO", by_selector));

    x << category("AcquisitionControl",
                  {"AcquisitionMode", "AcquisitionStart", "AcquisitionStop", "AcquisitionLineRate",
                   "ExposureTime", "TriggerSelector", "TriggerMode", "TriggerSource",
                   "TriggerSoftware", "ScanLength"});
    x << enumeration("AcquisitionMode", {{"Continuous", 1}}, "AcquisitionModeReg");
    x << reg("IntReg", "AcquisitionModeReg", ARV_FAKE_CAMERA_REGISTER_ACQUISITION_MODE, 4, "RW");
    x << command("AcquisitionStart", "AcquisitionCommandReg", 1);
    x << command("AcquisitionStop", "AcquisitionCommandReg", 0);
    x << reg("IntReg", "AcquisitionCommandReg", ARV_FAKE_CAMERA_REGISTER_ACQUISITION, 4, "RW");
    x << standard(reg("FloatReg", "AcquisitionLineRate", kRegLineRate, 8, "RW"));
    x << "<Float Name=\"ExposureTime\" NameSpace=\"Standard\"><pValue>ExposureTimeConv</pValue>"
         "<Min>1.0</Min><Max>100000.0</Max><Unit>us</Unit></Float>\n"
         "<Converter Name=\"ExposureTimeConv\" NameSpace=\"Custom\"><FormulaTo>FROM</FormulaTo>"
         "<FormulaFrom>TO</FormulaFrom><pValue>ExposureTimeReg</pValue></Converter>\n";
    x << reg("IntReg", "ExposureTimeReg", ARV_FAKE_CAMERA_REGISTER_EXPOSURE_TIME_US, 4, "RW");
    x << enumeration("TriggerSelector", {{"FrameStart", 0}}, "TriggerSelectorValue");
    x << "<Integer Name=\"TriggerSelectorValue\" NameSpace=\"Custom\"><Value>0</Value>"
         "</Integer>\n";
    // TriggerMode/Source are the client's wish; the server drives the fake camera's own
    // trigger registers from them (a software trigger starts a whole scan, not one block).
    x << enumeration("TriggerMode", {{"Off", 0}, {"On", 1}}, "TriggerModeReg");
    x << reg("IntReg", "TriggerModeReg", kRegTriggerMode, 4, "RW");
    x << enumeration("TriggerSource", {{"Software", 1}}, "TriggerSourceReg");
    x << reg("IntReg", "TriggerSourceReg", kRegTriggerSource, 4, "RW");
    x << command("TriggerSoftware", "TriggerSoftwareReg", 1);
    x << reg("IntReg", "TriggerSoftwareReg", ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOFTWARE, 4, "RW");
    x << "<Integer Name=\"ScanLength\" NameSpace=\"Custom\"><pValue>ScanLengthReg</pValue>"
         "<Min>0</Min><Max>1000000</Max><Unit>profiles</Unit></Integer>\n";
    x << reg("IntReg", "ScanLengthReg", kRegScanLength, 4, "RW");
    x << integer("ScanCount", "ScanCountReg");
    x << reg("IntReg", "ScanCountReg", kRegScanCount, 4, "RO");

    x << category("EncoderControl", {"EncoderResolution", "StageYOrigin"});
    x << standard(reg("FloatReg", "EncoderResolution", kRegEncoderResolution, 8, "RO"));
    x << reg("FloatReg", "StageYOrigin", kRegStageYOrigin, 8, "RO");

    x << category("BlockInfoControl", {"BlockInfoAddress", "BlockInfoSlotBytes", "BlockInfoSlots"});
    x << integer("BlockInfoAddress", "BlockInfoAddressReg");
    x << reg("IntReg", "BlockInfoAddressReg", kRegRingAddress, 4, "RO");
    x << integer("BlockInfoSlotBytes", "BlockInfoSlotBytesReg");
    x << reg("IntReg", "BlockInfoSlotBytesReg", kRegRingSlotBytes, 4, "RO");
    x << integer("BlockInfoSlots", "BlockInfoSlotsReg");
    x << reg("IntReg", "BlockInfoSlotsReg", kRegRingSlots, 4, "RO");

    x << category("TransportLayerControl", {"PayloadSize", "GevSCPSPacketSize"});
    x << "<IntSwissKnife Name=\"PayloadSize\" NameSpace=\"Standard\">"
         "<pVariable Name=\"WIDTH\">Width</pVariable><pVariable Name=\"HEIGHT\">Height"
         "</pVariable><pVariable Name=\"PIXELFORMAT\">PixelFormat</pVariable>"
         "<Formula>WIDTH * HEIGHT * ((PIXELFORMAT&gt;&gt;16)&amp;0xFF) / 8</Formula>"
         "</IntSwissKnife>\n";
    x << "<Integer Name=\"GevSCPSPacketSize\" NameSpace=\"Standard\"><pValue>"
         "GevSCPSPacketSizeReg</pValue><Min>576</Min><Max>65000</Max></Integer>\n";
    x << reg("IntReg", "GevSCPSPacketSizeReg", 0x0d04, 4, "RW");
    x << "<Integer Name=\"TLParamsLocked\"><Visibility>Invisible</Visibility><Value>0</Value>"
         "<Min>0</Min><Max>1</Max></Integer>\n";
    x << "<Port Name=\"Device\" NameSpace=\"Standard\"></Port>\n";
    x << "</RegisterDescription>\n";
    return x.str();
}

}  // namespace pickcell::simcam
