#include "simcam/sim_camera_server.h"

#include <arpa/inet.h>
#include <arv.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <future>

#include "acquisition/block_info.h"
#include "core/error.h"
#include "simcam/genicam_xml.h"
#include "simcam/register_map.h"

namespace pickcell {
namespace {

constexpr uint16_t kGvcpPort = 3956;

// The fake camera binds its GVCP port without complaint when another camera holds it,
// and then never answers (gige.md): check the port ourselves first.
void checkPortFree(const std::string& address) {
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(kGvcpPort);
    if (inet_pton(AF_INET, address.c_str(), &sa.sin_addr) != 1)
        throw Error("simulated camera: '" + address + "' is not an IPv4 address");
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) throw Error("simulated camera: cannot create a UDP socket");
    const int rc = bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa);
    const int err = errno;
    close(fd);
    if (rc == 0) return;
    if (err == EADDRINUSE)
        throw Error("simulated camera: GVCP port 3956 on " + address +
                    " is already in use (another camera serves there)");
    throw Error("simulated camera: cannot bind " + address + ":3956: " + std::strerror(err));
}

// A temporary file holding the XML: arv_gv_fake_camera_new_full() reads it by name.
std::string writeTempXml(const std::string& xml) {
    char path[] = "/tmp/pickcell-simcam-XXXXXX.xml";
    const int fd = mkstemps(path, 4);
    if (fd < 0) throw Error("simulated camera: cannot create a temporary GenICam file");
    const bool ok = write(fd, xml.data(), xml.size()) == static_cast<ssize_t>(xml.size());
    close(fd);
    if (!ok) {
        unlink(path);
        throw Error("simulated camera: cannot write the temporary GenICam file");
    }
    return path;
}

}  // namespace

bool SimCameraParams::isValid(std::string* error) const {
    std::string e;
    if (serial.empty() || serial.size() > 15)
        e = "serial must have 1 to 15 characters";
    else if (vendor.size() > 31 || model.size() > 31 || firmware.size() > 31)
        e = "vendor, model and firmware must have at most 31 characters";
    else if (sensor_width < 1 || sensor_width > 16384)
        e = "sensor_width must be in [1, 16384]";
    else if (default_profiles_per_block < 1 ||
             default_profiles_per_block > static_cast<int>(simcam::kMaxProfilesPerBlock))
        e = "default_profiles_per_block must be in [1, " +
            std::to_string(simcam::kMaxProfilesPerBlock) + "]";
    else if (!(default_line_rate_hz > 0.0))
        e = "default_line_rate_hz must be positive";
    else if (!(encoder_resolution_mm != 0.0 && std::isfinite(encoder_resolution_mm)))
        e = "encoder_resolution_mm must be finite and non-zero";
    if (error) *error = e;
    return e.empty();
}

SimCameraParams simCameraParamsFor(const Recording& rec, SimCameraParams base) {
    base.sensor_width = rec.cols;
    // The recording's x axis starts at its own first column, which was sensor column
    // roi_offset: move the offset back to sensor column 0.
    base.sensor_to_world.x.scale = rec.sensor_to_world.x.scale;
    base.sensor_to_world.x.offset =
        rec.sensor_to_world.x.offset - rec.sensor_to_world.x.scale * rec.scan.roi_offset;
    base.sensor_to_world.z = rec.sensor_to_world.z;
    base.missing_value = rec.missing_value;
    return base;
}

struct SimCameraServer::Impl {
    SimCameraParams params;
    ScanSource source;
    ArvGvFakeCamera* gv = nullptr;
    ArvFakeCamera* cam = nullptr;

    // Scan state: touched only on the fake camera's thread (inside the fill callback).
    std::future<std::optional<Recording>> next;
    bool exhausted = false;
    std::optional<Recording> scan;
    uint32_t scan_id = 0;
    uint32_t next_block = 0;
    uint32_t blocks_in_scan = 0;
    uint32_t scan_profiles = 0;
    uint32_t block_height = 0;  // Height at the scan's start: the scan is cut in these

    std::atomic<int> scans{0};
    std::atomic<long> blocks{0};

    uint32_t reg(uint32_t address) const {
        guint32 v = 0;
        arv_fake_camera_read_register(cam, address, &v);
        return v;
    }
    void setReg(uint32_t address, uint32_t v) { arv_fake_camera_write_register(cam, address, v); }
    double regDouble(uint32_t address) const {
        uint8_t b[8];
        arv_fake_camera_read_memory(cam, address, 8, b);
        uint64_t u = 0;
        for (uint8_t byte : b) u = (u << 8) | byte;
        double d;
        std::memcpy(&d, &u, 8);
        return d;
    }
    void setDouble(uint32_t address, double d) {
        uint64_t u;
        std::memcpy(&u, &d, 8);
        uint8_t b[8];
        for (int i = 0; i < 8; ++i) b[i] = static_cast<uint8_t>(u >> (56 - 8 * i));
        arv_fake_camera_write_memory(cam, address, 8, b);
    }
    void setString(uint32_t address, const std::string& s, std::size_t length) {
        std::string padded = s.substr(0, length - 1);
        padded.resize(length, '\0');
        arv_fake_camera_write_memory(cam, address, static_cast<guint32>(length), padded.data());
    }

    std::optional<Recording> fetch() {
        try {
            return source();
        } catch (const std::exception& e) {
            std::fprintf(stderr, "simulated camera: scene source failed: %s\n", e.what());
            return std::nullopt;
        }
    }
    void prefetch() {
        next = std::async(std::launch::async, [this] { return fetch(); });
    }

    std::optional<Recording> takeNext() {
        if (exhausted) return std::nullopt;
        std::optional<Recording> r = params.prefetch ? next.get() : fetch();
        if (r && (r->cols != params.sensor_width ||
                  r->raw.size() != static_cast<std::size_t>(r->rows) * r->cols ||
                  r->row_info.size() != static_cast<std::size_t>(r->rows))) {
            std::fprintf(stderr,
                         "simulated camera: scene of %d x %d does not fit a %d-column sensor\n",
                         r->rows, r->cols, params.sensor_width);
            r.reset();
        }
        if (!r) {
            exhausted = true;
            return std::nullopt;
        }
        if (params.prefetch) prefetch();
        return r;
    }

    // One block every Height / AcquisitionLineRate seconds, in both trigger modes.
    void pace(uint32_t height) {
        const double rate = regDouble(simcam::kRegLineRate);
        if (!(rate > 0.0) || height == 0) return;
        const double period_us = std::max(100.0, std::round(height * 1e6 / rate));
        setReg(ARV_FAKE_CAMERA_REGISTER_ACQUISITION_FRAME_PERIOD_US,
               static_cast<uint32_t>(period_us));
        arv_fake_camera_set_trigger_frequency(cam, 1e6 / period_us);
    }

    void startScan(BlockInfo& info) {
        scan = takeNext();
        if (!scan) {
            info.source_exhausted = true;
            return;
        }
        const uint32_t length = reg(simcam::kRegScanLength);
        scan_profiles = static_cast<uint32_t>(scan->rows);
        if (length > 0) scan_profiles = std::min(scan_profiles, length);
        block_height = reg(ARV_FAKE_CAMERA_REGISTER_HEIGHT);
        blocks_in_scan = (scan_profiles + block_height - 1) / block_height;
        next_block = 0;
        ++scan_id;
        setReg(simcam::kRegScanCount, scan_id);
        scans = static_cast<int>(scan_id);
    }

    void fill(ArvBuffer* buffer, ArvPixelFormat pixel_format) {
        const uint32_t width = reg(ARV_FAKE_CAMERA_REGISTER_WIDTH);
        const uint32_t height = reg(ARV_FAKE_CAMERA_REGISTER_HEIGHT);
        const uint32_t x0 = reg(ARV_FAKE_CAMERA_REGISTER_X_OFFSET);
        const bool client_trigger = reg(simcam::kRegTriggerMode) == 1;
        // While waiting for a trigger the fake camera runs in trigger mode; a block that
        // arrives then was triggered. In free-running mode every block is wanted.
        const bool solicited =
            !client_trigger || reg(ARV_FAKE_CAMERA_REGISTER_TRIGGER_MODE) == 1 || scan;
        pace(height);

        BlockInfo info;
        info.frame_id = static_cast<uint32_t>(arv_buffer_get_frame_id(buffer) & 0xffff);
        if (!scan && solicited) startScan(info);

        auto* data = static_cast<uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
        const std::size_t bytes_per_pixel = ARV_PIXEL_FORMAT_BIT_PER_PIXEL(pixel_format) / 8;
        const std::size_t payload = std::size_t{width} * height * bytes_per_pixel;
        const bool range_format = pixel_format == simcam::kPixelFormatCoord3dC16;
        if (scan && range_format && height == block_height) {
            const Recording& r = *scan;
            info.scan_id = scan_id;
            info.block_index = next_block;
            info.blocks_in_scan = blocks_in_scan;
            info.first_profile = next_block * block_height;
            info.profiles = std::min(block_height, scan_profiles - info.first_profile);
            info.scan_profiles = scan_profiles;
            auto* out = reinterpret_cast<uint16_t*>(data);
            std::fill(out, out + std::size_t{width} * height, r.missing_value);
            const uint32_t cols =
                std::min<uint32_t>(width, x0 < static_cast<uint32_t>(r.cols) ? r.cols - x0 : 0);
            for (uint32_t k = 0; k < info.profiles; ++k) {
                const std::size_t row = info.first_profile + k;
                std::memcpy(out + std::size_t{k} * width, &r.raw[row * r.cols + x0],
                            cols * sizeof(uint16_t));
                info.encoder.push_back(r.row_info[row].encoder);
                info.timestamp_s.push_back(r.row_info[row].timestamp_s);
            }
            if (++next_block == blocks_in_scan) scan.reset();
        } else {
            // Idle block, or a configuration the camera cannot serve: no range data.
            if (range_format) {
                auto* out = reinterpret_cast<uint16_t*>(data);
                std::fill(out, out + std::size_t{width} * height, params.missing_value);
            } else {
                std::memset(data, 0, payload);
            }
            scan.reset();
        }

        // Between scans wait for the next software trigger; during a scan run free so its
        // blocks follow at the block period. A trigger written during a scan stays pending
        // in the trigger register and starts the next scan at once.
        setReg(ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOURCE, 1);
        setReg(ARV_FAKE_CAMERA_REGISTER_TRIGGER_MODE, client_trigger && !scan ? 1 : 0);

        // Header first, then the entries: a client that reads the slot in several GVCP
        // READMEMs while it is rewritten sees the new frame id when it reads the header
        // again afterwards (block_info.h), so a torn read is never taken for data.
        const std::vector<uint8_t> slot = encodeBlockInfo(info);
        const uint32_t at =
            simcam::kRingAddress + (info.frame_id % simcam::kRingSlots) * simcam::kRingSlotBytes;
        const guint32 header = std::min<guint32>(block_info::kHeaderBytes, slot.size());
        arv_fake_camera_write_memory(cam, at, header, slot.data());
        if (slot.size() > header)
            arv_fake_camera_write_memory(
                cam, at + header, static_cast<guint32>(slot.size()) - header, slot.data() + header);
        ++blocks;
    }

    static void fillCallback(ArvBuffer* buffer, void* self, guint32, guint32,
                             ArvPixelFormat pixel_format) {
        static_cast<Impl*>(self)->fill(buffer, pixel_format);
    }

    void initRegisters() {
        const SimCameraParams& p = params;
        setString(simcam::kRegVendorName, p.vendor, 32);
        setString(simcam::kRegModelName, p.model, 32);
        setString(simcam::kRegDeviceVersion, p.model + " " + p.firmware, 32);
        setString(simcam::kRegFirmwareVersion, p.firmware, 32);
        setReg(ARV_FAKE_CAMERA_REGISTER_SENSOR_WIDTH, p.sensor_width);
        setReg(ARV_FAKE_CAMERA_REGISTER_SENSOR_HEIGHT, simcam::kMaxProfilesPerBlock);
        setReg(ARV_FAKE_CAMERA_REGISTER_WIDTH, p.sensor_width);
        setReg(ARV_FAKE_CAMERA_REGISTER_HEIGHT, p.default_profiles_per_block);
        setReg(ARV_FAKE_CAMERA_REGISTER_X_OFFSET, 0);
        setReg(ARV_FAKE_CAMERA_REGISTER_PIXEL_FORMAT,
               p.offer_coord3d ? simcam::kPixelFormatCoord3dC16 : simcam::kPixelFormatMono16);
        setReg(ARV_FAKE_CAMERA_REGISTER_EXPOSURE_TIME_US, 100);
        setReg(ARV_FAKE_CAMERA_REGISTER_TRIGGER_MODE, 0);
        setReg(ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOURCE, 1);
        setReg(simcam::kRegTriggerMode, 0);
        setReg(simcam::kRegTriggerSource, 1);
        setReg(simcam::kRegScan3dSelector, 0);
        setReg(simcam::kRegScan3dDistanceUnit, 0);
        setReg(simcam::kRegScan3dInvalidFlag, 1);
        const double scale[3] = {p.sensor_to_world.x.scale, 1.0, p.sensor_to_world.z.scale};
        const double offset[3] = {p.sensor_to_world.x.offset, 0.0, p.sensor_to_world.z.offset};
        for (int i = 0; i < 3; ++i) {
            setDouble(simcam::kRegScan3dScale + 8 * i, scale[i]);
            setDouble(simcam::kRegScan3dOffset + 8 * i, offset[i]);
            setDouble(simcam::kRegScan3dInvalidValue + 8 * i, p.missing_value);
        }
        setDouble(simcam::kRegLineRate, p.default_line_rate_hz);
        setDouble(simcam::kRegEncoderResolution, p.encoder_resolution_mm);
        setDouble(simcam::kRegStageYOrigin, p.stage_y_origin_mm);
        setReg(simcam::kRegScanLength, 0);
        setReg(simcam::kRegScanCount, 0);
        setReg(simcam::kRegRingAddress, simcam::kRingAddress);
        setReg(simcam::kRegRingSlotBytes, simcam::kRingSlotBytes);
        setReg(simcam::kRegRingSlots, simcam::kRingSlots);
        pace(p.default_profiles_per_block);
    }
};

SimCameraServer::SimCameraServer(const SimCameraParams& params, ScanSource source)
    : impl_(std::make_unique<Impl>()) {
    std::string error;
    if (!params.isValid(&error)) throw Error("simulated camera: " + error);
    if (!source) throw Error("simulated camera: no scan source given");
    checkPortFree(params.address);
    impl_->params = params;
    impl_->source = std::move(source);

    const std::string xml_path = writeTempXml(simcam::genicamXml(params.offer_coord3d));
    impl_->gv = arv_gv_fake_camera_new_full(params.address.c_str(), params.serial.c_str(),
                                            xml_path.c_str());
    unlink(xml_path.c_str());  // read at construction
    if (impl_->gv == nullptr || !arv_gv_fake_camera_is_running(impl_->gv)) {
        if (impl_->gv) g_object_unref(impl_->gv);
        throw Error("simulated camera: cannot serve on " + params.address +
                    " (no such local address?)");
    }
    impl_->cam = arv_gv_fake_camera_get_fake_camera(impl_->gv);
    // Registers first, the fill callback last: the camera thread is already running, but
    // no client can stream before it finds a consistent register space.
    impl_->initRegisters();
    if (params.prefetch) impl_->prefetch();
    arv_fake_camera_set_fill_pattern(impl_->cam, &Impl::fillCallback, impl_.get());
}

SimCameraServer::~SimCameraServer() {
    g_object_unref(impl_->gv);  // joins the camera thread (it polls every 100 ms at most)
    if (impl_->next.valid()) impl_->next.wait();
}

int SimCameraServer::scansServed() const { return impl_->scans.load(); }
long SimCameraServer::blocksSent() const { return impl_->blocks.load(); }

}  // namespace pickcell
