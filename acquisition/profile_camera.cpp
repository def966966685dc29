#include "acquisition/profile_camera.h"

#include <arpa/inet.h>
#include <arv.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <future>
#include <optional>

#include "acquisition/block_info.h"
#include "acquisition/camera_reaper.h"
#include "calibration/sensor_to_world.h"
#include "calibration/stage_model.h"
#include "core/error.h"
#include "core/params.h"
#include "core/version.h"

namespace pickcell {
namespace {

// Empties a recording. (Assigning Recording{} trips GCC 12's -Wmaybe-uninitialized on
// the moved-from temporary's vectors, a false positive.)
void discard(Recording& rec) {
    Recording none;
    std::swap(rec, none);
}

using Clock = std::chrono::steady_clock;
using Code = CameraStatus::Code;
using Status = ScanResult::Status;
constexpr uint32_t kCoord3dC16 = 0x011000B8;  // PFNC

// Owns a GError; every Aravis call below reports into one.
struct GErr {
    GError* e = nullptr;
    ~GErr() { g_clear_error(&e); }
    GError** out() {
        g_clear_error(&e);
        return &e;
    }
    explicit operator bool() const { return e != nullptr; }
    bool is(int code) const { return e && e->domain == ARV_DEVICE_ERROR && e->code == code; }
    std::string text() const { return e ? e->message : "no error"; }
};

CameraStatus fail(Code code, std::string message) { return {code, std::move(message)}; }

std::string nowUtc() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

struct ProfileCamera::Impl {
    AcquisitionParams p;
    ArvCamera* camera = nullptr;
    ArvStream* stream = nullptr;
    CameraStatus status;
    CameraIdentity identity;
    Scan3dInfo scan3d;
    uint32_t ring_address = 0, ring_slot_bytes = 0, ring_slots = 0;
    uint32_t last_scan_id = 0;  // newest scan seen: older blocks are stale
    int width = 0;
    // Destination of block-info reads. Shared with the read itself: a read abandoned at its
    // deadline still writes here later, possibly after this object is gone (valgrind found
    // that write into freed memory); a new connection gets a new buffer.
    std::shared_ptr<std::vector<uint8_t>> slot;
    ColumnCorrection correction;  // from acquisition.column_correction_file, empty = none
    CellMapping mapping;          // raw -> cells for the open camera's ROI and Scan3d axes

    // Storage of a scan: allocated (and NaN-filled) in the block loop when the first block
    // arrives, so the last block only converts its own rows. Allocated on this thread on
    // purpose: glibc then reuses the memory of a map the caller has freed, while a fresh
    // 30 MB map costs ~100 ms CPU of page faults on the 2-core build VM (measured; on a helper
    // thread every map came from a new arena, fresh, and blocks were lost). The storage of a
    // failed attempt is kept for the retry: blocks must tile the rows, so every cell and raw
    // value is overwritten.
    struct ScanStorage {
        RangeMap map;
        std::vector<uint16_t> raw;
    };
    std::optional<ScanStorage> spare;

    void recycle(ScanResult& r) {
        if (r.map.empty()) return;
        spare = ScanStorage{std::move(r.map), std::move(r.recording.raw)};
    }
    ScanStorage takeStorage(int rows) {
        if (spare) {
            ScanStorage s = std::move(*spare);
            spare.reset();
            if (s.map.rows() == rows && s.map.cols() == width &&
                s.raw.size() == std::size_t(rows) * std::size_t(width))
                return s;
        }
        return {RangeMap(rows, width),
                std::vector<uint16_t>(std::size_t(rows) * std::size_t(width))};
    }
    // A register access that outlived its deadline: the camera must not be freed under it.
    std::shared_ptr<std::future<bool>> inflight;

    ArvDevice* device() const { return arv_camera_get_device(camera); }
    std::string where() const { return "camera at " + p.address; }

    void release(bool camera_may_be_dead) {
        if (!camera && !stream) return;
        if (!camera_may_be_dead && camera) {
            GErr err;
            arv_camera_stop_acquisition(camera, err.out());
            camera_may_be_dead = static_cast<bool>(err);
        }
        if (camera_may_be_dead) {
            std::function<void()> wait_inflight;
            if (inflight) wait_inflight = [f = std::move(inflight)] { f->wait(); };
            // ~20 s on a dead camera: never on the caller
            reapCamera(camera, stream, std::move(wait_inflight));
        } else {
            if (stream) g_object_unref(stream);
            g_object_unref(camera);
        }
        camera = nullptr;
        stream = nullptr;
    }

    CameraStatus checkParams() const {
        std::string error;
        if (!isValid(p, &error)) return fail(Code::kBadConfig, "acquisition: " + error);
        in_addr a{};
        if (inet_pton(AF_INET, p.address.c_str(), &a) != 1)
            return fail(Code::kBadConfig, "acquisition: 'address' = '" + p.address +
                                              "' is not an IPv4 address (cameras are opened "
                                              "by address, never by discovery)");
        const double period_us = 1e6 / p.profile_rate_hz;
        if (p.exposure_us > period_us)
            return fail(Code::kBadConfig,
                        "acquisition: 'exposure_us' = " + std::to_string(p.exposure_us) +
                            " is longer than one profile period (" + std::to_string(period_us) +
                            " us at profile_rate_hz = " + std::to_string(p.profile_rate_hz) + ")");
        return {Code::kOk, "ok"};
    }

    CameraStatus connect() {
        GErr err;
        camera = arv_camera_new(p.address.c_str(), err.out());
        if (!camera) {
            if (err.is(ARV_DEVICE_ERROR_NOT_FOUND))
                return fail(Code::kNotFound, "no GigE Vision camera answers at " + p.address +
                                                 " (GVCP port 3956): check power, cable and "
                                                 "the camera's IP address");
            return fail(Code::kError, "cannot open " + where() + ": " + err.text());
        }
        if (!arv_camera_is_gv_device(camera))
            return fail(Code::kWrongCamera, p.address + " is not a GigE Vision camera");
        if (!arv_gv_device_is_controller(ARV_GV_DEVICE(device())))
            return fail(Code::kNotController,
                        where() +
                            " is controlled by another client (another pickcell or a "
                            "viewer); close it, or wait ~3 s after it died");
        arv_camera_set_range_check_policy(camera, ARV_RANGE_CHECK_POLICY_ENABLE);
        return {Code::kOk, "ok"};
    }

    std::string text(const char* feature) const {
        GErr err;
        const char* s = arv_camera_get_string(camera, feature, err.out());
        return s && !err ? s : "";
    }

    CameraStatus readIdentity() {
        identity = {};
        identity.vendor = text("DeviceVendorName");
        identity.model = text("DeviceModelName");
        identity.serial = text("DeviceSerialNumber");
        if (identity.serial.empty()) identity.serial = text("DeviceID");
        identity.firmware = text("DeviceFirmwareVersion");
        if (identity.firmware.empty()) identity.firmware = text("DeviceVersion");
        identity.address = p.address;
        if (!p.serial.empty() && identity.serial != p.serial)
            return fail(Code::kWrongCamera, where() + " has serial '" + identity.serial +
                                                "', expected '" + p.serial + "'");
        return {Code::kOk, "ok"};
    }

    CameraStatus selectRangeFormat() {
        GErr err;
        arv_camera_set_pixel_format(camera, kCoord3dC16, err.out());
        if (err || arv_camera_get_pixel_format(camera, nullptr) != kCoord3dC16) {
            guint n = 0;
            const char** formats =
                arv_camera_dup_available_pixel_formats_as_strings(camera, &n, nullptr);
            std::string list;
            for (guint i = 0; i < n; ++i) list += std::string(i ? ", " : "") + formats[i];
            g_free(formats);
            return fail(Code::kWrongCamera,
                        where() + " (" + identity.vendor + " " + identity.model +
                            ") does not deliver PixelFormat Coord3D_C16 (offers: " + list +
                            "): not a profile camera in range mode");
        }
        return {Code::kOk, "ok"};
    }

    bool readFloat(const char* feature, double* v, std::string* missing) {
        GErr err;
        *v = arv_camera_get_float(camera, feature, err.out());
        if (err && missing->empty()) *missing = feature;
        return !err;
    }

    CameraStatus readScan3d() {
        scan3d = {};
        std::string missing;
        GErr err;
        arv_camera_set_string(camera, "Scan3dCoordinateSelector", "CoordinateA", err.out());
        if (err) missing = "Scan3dCoordinateSelector";
        readFloat("Scan3dCoordinateScale", &scan3d.coordinate_a.scale, &missing);
        readFloat("Scan3dCoordinateOffset", &scan3d.coordinate_a.offset, &missing);
        arv_camera_set_string(camera, "Scan3dCoordinateSelector", "CoordinateC", err.out());
        readFloat("Scan3dCoordinateScale", &scan3d.coordinate_c.scale, &missing);
        readFloat("Scan3dCoordinateOffset", &scan3d.coordinate_c.offset, &missing);
        readFloat("Scan3dInvalidDataValue", &scan3d.invalid_data_value, &missing);
        scan3d.invalid_data_flag =
            arv_camera_get_boolean(camera, "Scan3dInvalidDataFlag", err.out()) && !err;
        scan3d.distance_unit = text("Scan3dDistanceUnit");
        if (!missing.empty())
            return fail(Code::kWrongCamera, where() + " lacks the SFNC 3D feature " + missing +
                                                ": not a Scan3d profile camera");
        if (scan3d.distance_unit != "Millimeter")
            return fail(Code::kWrongCamera, where() + " reports distances in '" +
                                                scan3d.distance_unit + "', expected Millimeter");
        std::string none;
        readFloat("EncoderResolution", &scan3d.encoder_resolution_mm, &none);
        readFloat("StageYOrigin", &scan3d.stage_y_origin_mm, &none);
        scan3d.sensor_width =
            static_cast<int>(arv_camera_get_integer(camera, "SensorWidth", nullptr));
        gint hmin = 0, hmax = 0;
        arv_camera_get_height_bounds(camera, &hmin, &hmax, nullptr);
        scan3d.max_profiles_per_block = hmax;

        ring_address =
            static_cast<uint32_t>(arv_camera_get_integer(camera, "BlockInfoAddress", err.out()));
        if (err)
            return fail(Code::kWrongCamera,
                        where() +
                            " offers no per-profile block info (BlockInfoAddress); chunk "
                            "data of real cameras is not supported yet");
        ring_slot_bytes =
            static_cast<uint32_t>(arv_camera_get_integer(camera, "BlockInfoSlotBytes", nullptr));
        ring_slots =
            static_cast<uint32_t>(arv_camera_get_integer(camera, "BlockInfoSlots", nullptr));
        if (ring_slots == 0 || ring_slot_bytes < block_info::kHeaderBytes)
            return fail(Code::kWrongCamera, where() + " reports an empty block-info ring");
        return {Code::kOk, "ok"};
    }

    CameraStatus set(const char* what, bool ok, const GErr& err) {
        if (ok && !err) return {Code::kOk, "ok"};
        return fail(Code::kRejected,
                    where() + " rejected " + what + (err ? ": " + err.text() : std::string()));
    }

    CameraStatus configure() {
        const int sensor = scan3d.sensor_width;
        width = p.roi_width > 0 ? p.roi_width : sensor - p.roi_offset;
        if (width < 1 || p.roi_offset + width > sensor)
            return fail(Code::kRejected,
                        "ROI rejected: roi_offset " + std::to_string(p.roi_offset) +
                            " + roi_width " + std::to_string(width) + " exceeds the " +
                            std::to_string(sensor) + "-column sensor of " + where());
        if (p.profiles_per_block > scan3d.max_profiles_per_block)
            return fail(Code::kRejected,
                        "profiles_per_block = " + std::to_string(p.profiles_per_block) +
                            " exceeds the largest block of " + where() + " (" +
                            std::to_string(scan3d.max_profiles_per_block) + ")");
        GErr err;
        CameraStatus s;
        // OffsetX first to 0 so any Width fits, then Width, then the real offset.
        arv_camera_set_integer(camera, "OffsetX", 0, err.out());
        if (!err) arv_camera_set_integer(camera, "Width", width, err.out());
        if (!err) arv_camera_set_integer(camera, "OffsetX", p.roi_offset, err.out());
        if (!(s = set(("ROI (width " + std::to_string(width) + ", offset " +
                       std::to_string(p.roi_offset) + ")")
                          .c_str(),
                      arv_camera_get_integer(camera, "Width", nullptr) == width &&
                          arv_camera_get_integer(camera, "OffsetX", nullptr) == p.roi_offset,
                      err))
                 .ok())
            return s;
        arv_camera_set_integer(camera, "Height", p.profiles_per_block, err.out());
        if (!(s = set("profiles_per_block (Height)",
                      arv_camera_get_integer(camera, "Height", nullptr) == p.profiles_per_block,
                      err))
                 .ok())
            return s;
        arv_camera_set_float(camera, "AcquisitionLineRate", p.profile_rate_hz, err.out());
        if (!(s = set("profile_rate_hz (AcquisitionLineRate)", true, err)).ok()) return s;
        arv_camera_set_float(camera, "ExposureTime", p.exposure_us, err.out());
        if (!(s = set("exposure_us (ExposureTime)", true, err)).ok()) return s;
        if (arv_camera_is_feature_available(camera, "ScanLength", nullptr)) {
            arv_camera_set_integer(camera, "ScanLength", p.profiles_per_scan, err.out());
            if (!(s = set("profiles_per_scan (ScanLength)", true, err)).ok()) return s;
        }
        arv_camera_set_string(camera, "TriggerSelector", "FrameStart", err.out());
        if (!err)
            arv_camera_set_string(camera, "TriggerMode", p.trigger == "software" ? "On" : "Off",
                                  err.out());
        if (!err && p.trigger == "software")
            arv_camera_set_string(camera, "TriggerSource", "Software", err.out());
        if (!(s = set(("trigger '" + p.trigger + "'").c_str(), true, err)).ok()) return s;
        arv_camera_gv_set_packet_size(camera, p.packet_size, err.out());
        if (!(s = set("packet_size (GevSCPSPacketSize)", true, err)).ok()) return s;
        return {Code::kOk, "ok"};
    }

    // Loads the column correction and fixes the per-column tables once per connection, so
    // converting a block costs one multiply-add per cell.
    CameraStatus prepareMapping() {
        correction = {};
        if (!p.column_correction_file.empty()) {
            try {
                correction = loadColumnCorrection(p.column_correction_file);
            } catch (const FileError& e) {
                return fail(Code::kBadConfig,
                            std::string("acquisition: 'column_correction_file': ") + e.what());
            }
            if (correction.z_offset_mm.size() != static_cast<std::size_t>(scan3d.sensor_width))
                return fail(Code::kBadConfig,
                            "acquisition: 'column_correction_file' " + p.column_correction_file +
                                " holds " + std::to_string(correction.z_offset_mm.size()) +
                                " column offsets, but the sensor of " + where() + " has " +
                                std::to_string(scan3d.sensor_width) + " columns");
        }
        mapping = cellMapping(worldMapping(), width, missingValue(), correction, p.roi_offset);
        return {Code::kOk, "ok"};
    }

    SensorToWorld worldMapping() const {
        return sensorToWorld(scan3d.coordinate_a, scan3d.coordinate_c, p.roi_offset);
    }
    uint16_t missingValue() const { return static_cast<uint16_t>(scan3d.invalid_data_value); }

    StageModel stageModel() const {
        StageModel stage;
        stage.source = p.y_source == "encoder" ? StageModel::Source::kEncoder
                                               : StageModel::Source::kConstantSpeed;
        stage.encoder_resolution_mm =
            p.encoder_resolution_mm != 0.0 ? p.encoder_resolution_mm : scan3d.encoder_resolution_mm;
        stage.speed_mm_s = p.stage_speed_mm_s;
        stage.y_origin_mm = scan3d.stage_y_origin_mm + p.y_offset_mm;
        return stage;
    }

    CameraStatus startStream() {
        // As root Aravis would switch to a packet socket; keep root and non-root alike.
        arv_camera_gv_set_stream_options(camera, ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED);
        GErr err;
        stream = arv_camera_create_stream(camera, nullptr, nullptr, err.out());
        if (!stream) {
            if (err.is(ARV_DEVICE_ERROR_NOT_CONTROLLER))
                return fail(Code::kNotController,
                            where() + " is controlled by another client; cannot stream");
            return fail(Code::kError, "cannot create the stream of " + where() + ": " + err.text());
        }
        // The fake camera cannot resend; a resend request would only delay the verdict.
        g_object_set(stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_FIXED,
                     "socket-buffer-size", p.socket_buffer_bytes, "packet-resend",
                     ARV_GV_STREAM_PACKET_RESEND_NEVER, nullptr);
        const guint payload = arv_camera_get_payload(camera, err.out());
        if (err || payload == 0) return fail(Code::kError, "cannot read PayloadSize of " + where());
        for (int i = 0; i < p.stream_buffers; ++i)
            arv_stream_push_buffer(stream, arv_buffer_new(payload, nullptr));
        arv_camera_start_acquisition(camera, err.out());
        if (err)
            return fail(Code::kError, "cannot start acquisition on " + where() + ": " + err.text());
        slot = std::make_shared<std::vector<uint8_t>>(
            std::min<std::size_t>(ring_slot_bytes, block_info::slotBytes(p.profiles_per_block)));
        return {Code::kOk, "ok"};
    }

    CameraStatus open() {
        release(false);
        last_scan_id = 0;
        CameraStatus s = checkParams();
        if (s.ok()) s = connect();
        if (s.ok()) s = readIdentity();
        if (s.ok()) s = selectRangeFormat();
        if (s.ok()) s = readScan3d();
        if (s.ok() && p.y_source == "encoder" && p.encoder_resolution_mm == 0.0 &&
            scan3d.encoder_resolution_mm == 0.0)
            s = fail(Code::kBadConfig, where() +
                                           " reports no EncoderResolution: set "
                                           "acquisition.encoder_resolution_mm");
        if (s.ok()) s = configure();
        if (s.ok()) s = prepareMapping();
        if (s.ok()) s = startStream();
        if (!s.ok()) release(false);
        status = s;
        return s;
    }

    // Runs one GVCP access with a deadline. A camera that dies between two blocks makes
    // the access hang for Aravis' GVCP timeout (~2.5 s, not configurable in 0.8): run it
    // on a helper thread and give up after block_timeout_ms; false = timed out or failed.
    template <class F>
    bool withDeadline(F access) {
        auto f = std::make_shared<std::future<bool>>(
            std::async(std::launch::async, [access] { return static_cast<bool>(access()); }));
        if (f->wait_for(std::chrono::milliseconds(p.block_timeout_ms)) == std::future_status::ready)
            return f->get();
        inflight = std::move(f);
        return false;
    }

    // Reads the block info of a frame; false if the slot no longer describes it.
    enum class Slot { kOk, kOverwritten, kDead };
    Slot readSlot(uint32_t frame_id, BlockInfo* info) {
        const uint32_t at = ring_address + (frame_id % ring_slots) * ring_slot_bytes;
        ArvDevice* dev = device();
        std::shared_ptr<std::vector<uint8_t>> buf = slot;
        if (!withDeadline([dev, at, buf] {
                return arv_device_read_memory(dev, at, static_cast<guint32>(buf->size()),
                                              buf->data(), nullptr) != 0;
            }))
            return Slot::kDead;
        std::string why;
        if (!decodeBlockInfo(buf->data(), buf->size(), info, &why)) return Slot::kOverwritten;
        if (info->frame_id != (frame_id & 0xffff)) return Slot::kOverwritten;
        // A slot longer than one READMEM (512 bytes) is read in several; the camera may
        // rewrite it in between (it is 6 blocks behind). The camera writes a slot's header
        // first, so the same frame id read again now proves no entry read came from a later
        // block (a seqlock; measured: 11 of 30 free-running tests on a loaded machine had
        // a later block's encoder counts from entry 57 on without it).
        auto again = std::make_shared<std::array<uint8_t, 8>>();
        if (!withDeadline([dev, at, again] {
                return arv_device_read_memory(dev, at, static_cast<guint32>(again->size()),
                                              again->data(), nullptr) != 0;
            }))
            return Slot::kDead;
        return std::equal(again->begin(), again->end(), buf->begin()) ? Slot::kOk
                                                                      : Slot::kOverwritten;
    }

    void drain() {
        while (ArvBuffer* b = arv_stream_try_pop_buffer(stream)) arv_stream_push_buffer(stream, b);
    }

    uint64_t missingPackets() const {
        guint64 resent = 0, missing = 0;
        arv_gv_stream_get_statistics(ARV_GV_STREAM(stream), &resent, &missing);
        return missing;
    }

    ScanResult lost(ScanResult r, const std::string& why) {
        r.status = Status::kCameraLost;
        discard(r.recording);  // never hand on a partial map
        r.map = RangeMap{};
        r.message = where() + " " + why + ": it is gone; open() reconnects";
        release(true);
        status = fail(Code::kCameraLost, r.message);
        return r;
    }

    // One attempt: trigger (software mode) and collect the blocks of one scan.
    ScanResult attempt(ScanResult r) {
        const bool software = p.trigger == "software";
        if (software) {
            drain();  // idle blocks and leftovers of a failed scan; free-running keeps them

            ArvCamera* cam = camera;
            if (!withDeadline([cam] {
                    GErr err;
                    arv_camera_software_trigger(cam, err.out());
                    return !err;
                }))
                return lost(r, "did not take the software trigger");
        }
        const double block_period_ms = 1e3 * p.profiles_per_block / p.profile_rate_hz;
        const guint64 timeout_us =
            static_cast<guint64>((p.block_timeout_ms + block_period_ms) * 1e3);
        // A triggered scan waits at most one trigger tick (one block period) to start.
        Recording& rec = r.recording;
        const StageModel stage = stageModel();
        double slot_ms = 0.0;  // block-info read of the newest block
        bool in_scan = false;
        uint32_t scan_id = 0, next_block = 0, blocks_in_scan = 0;
        uint32_t next_row = 0;  // blocks must tile the scan's rows: every cell is written once
        int consecutive_timeouts = 0;
        std::string pending;            // failure seen on an incomplete buffer
        bool pending_was_last = false;  // ... which may have been the scan's last block
        const uint64_t missing0 = missingPackets();
        r.status = Status::kIncomplete;
        for (;;) {
            ArvBuffer* buffer = arv_stream_timeout_pop_buffer(stream, timeout_us);
            if (!buffer) {
                ++r.stats.timeouts;
                ++consecutive_timeouts;
                if (!pending.empty() && pending_was_last) {
                    // Nothing more was due: an incomplete last block, not a dead camera.
                    r.message = "incomplete scan: " + pending;
                    return r;
                }
                if (consecutive_timeouts >= p.max_timeouts)
                    return lost(r, "sent no block for " +
                                       std::to_string(consecutive_timeouts * timeout_us / 1000) +
                                       " ms (" + std::to_string(consecutive_timeouts) +
                                       " timeouts in a row)");
                continue;
            }
            consecutive_timeouts = 0;
            const Clock::time_point popped = Clock::now();
            const uint32_t frame_id = static_cast<uint32_t>(arv_buffer_get_frame_id(buffer));
            if (arv_buffer_get_status(buffer) != ARV_BUFFER_STATUS_SUCCESS) {
                // A dying camera leaves one incomplete buffer behind, and any register
                // read would then hang for the GVCP timeout (~2.5 s). So read nothing:
                // wait for the next block (alive) or for the timeouts (gone).
                ++r.stats.incomplete_buffers;
                arv_stream_push_buffer(stream, buffer);
                if (in_scan || software) {
                    pending = "block " + std::to_string(in_scan ? next_block : 0) + " of scan " +
                              (in_scan ? std::to_string(scan_id) : std::string("(new)")) +
                              " arrived incomplete";
                    pending_was_last = !in_scan || next_block + 1 == blocks_in_scan;
                }
                continue;
            }
            BlockInfo info;
            const Slot slot_state = readSlot(frame_id, &info);
            slot_ms = msSince(popped);
            if (slot_state == Slot::kDead) {
                arv_stream_push_buffer(stream, buffer);
                return lost(r, "stopped answering register reads");
            }
            std::string failure = pending;  // the camera is alive: now the failure counts
            if (!failure.empty()) {
            } else if (slot_state == Slot::kOverwritten) {
                ++r.stats.lost_blocks;
                if (in_scan || software)
                    failure = "the block info of frame " + std::to_string(frame_id) +
                              " was overwritten before it was read";
            } else if (info.idle()) {
                ++r.stats.discarded_blocks;
                if (info.source_exhausted) {
                    arv_stream_push_buffer(stream, buffer);
                    discard(rec);  // a scan cut short by the end of the source
                    r.map = RangeMap{};
                    r.status = Status::kNoScan;
                    r.message = where() + " has no scan to serve (its scene source is exhausted)";
                    return r;
                }
            } else if (info.scan_id <= last_scan_id) {
                ++r.stats.discarded_blocks;  // the rest of an older (failed) scan
            } else if (!in_scan && info.block_index != 0) {
                last_scan_id = info.scan_id;
                ++r.stats.lost_blocks;
                ++r.stats.discarded_blocks;
                if (software)
                    failure =
                        "the first block of scan " + std::to_string(info.scan_id) + " was lost";
            } else if (in_scan && (info.scan_id != scan_id || info.block_index != next_block)) {
                ++r.stats.lost_blocks;
                failure = "block " + std::to_string(next_block) + " of scan " +
                          std::to_string(scan_id) + " was lost";
            } else {
                if (!in_scan) {
                    in_scan = true;
                    scan_id = info.scan_id;
                    blocks_in_scan = info.blocks_in_scan;
                    rec.rows = static_cast<int>(info.scan_profiles);
                    rec.cols = width;
                    rec.row_info.assign(info.scan_profiles, RowInfo{});
                    ScanStorage storage = takeStorage(rec.rows);
                    rec.raw = std::move(storage.raw);
                    r.map = std::move(storage.map);
                }
                if (info.first_profile != next_row ||
                    info.first_profile + info.profiles > info.scan_profiles ||
                    (next_block + 1 == blocks_in_scan) !=
                        (info.first_profile + info.profiles == info.scan_profiles) ||
                    info.profiles > static_cast<uint32_t>(p.profiles_per_block)) {
                    failure = "block info of scan " + std::to_string(scan_id) + " is inconsistent";
                } else {
                    size_t size = 0;
                    const auto* data =
                        static_cast<const uint16_t*>(arv_buffer_get_data(buffer, &size));
                    const std::size_t need = std::size_t{info.profiles} * width;
                    if (size < need * sizeof(uint16_t)) {
                        failure = "block is shorter than its block info says";
                    } else {
                        const std::size_t first = std::size_t{info.first_profile} * width;
                        std::memcpy(&rec.raw[first], data, need * sizeof(uint16_t));
                        for (uint32_t k = 0; k < info.profiles; ++k) {
                            RowInfo& row = rec.row_info[info.first_profile + k];
                            row.encoder = info.encoder[k];
                            row.timestamp_s = info.timestamp_s[k];
                        }
                        // y of a row depends on that row (encoder) or on row 0 (constant
                        // speed), both known now; the rows still to come are rewritten when
                        // they arrive. The whole vector costs microseconds and keeps one
                        // formula (applyStageModel) for every row.
                        applyStageModel(stage, rec.row_info);
                        mapProfiles(mapping, data, &rec.row_info[info.first_profile],
                                    static_cast<int>(info.profiles), &r.map.cells()[first]);
                        ++r.stats.blocks;
                        ++next_block;
                        next_row += info.profiles;
                    }
                }
            }
            arv_stream_push_buffer(stream, buffer);
            if (!failure.empty()) {
                last_scan_id = std::max(last_scan_id, std::max(scan_id, info.scan_id));
                r.stats.lost_packets += missingPackets() - missing0;
                r.message = "incomplete scan: " + failure + " (" +
                            std::to_string(r.stats.lost_packets) + " packets lost)";
                return r;
            }
            if (in_scan && next_block == blocks_in_scan) {
                last_scan_id = scan_id;
                finish(rec, r.map);
                r.stats.lost_packets += missingPackets() - missing0;
                r.stats.last_block_to_map_ms = msSince(popped);
                r.stats.last_block_info_ms = slot_ms;
                r.status = Status::kOk;
                r.message = "ok";
                return r;
            }
        }
    }

    // Raw blocks -> calibrated recording (calibration/ holds the maths); the map's cells are
    // already converted, its metadata is set as toRangeMap() sets it.
    void finish(Recording& rec, RangeMap& map) const {
        rec.missing_value = missingValue();
        rec.sensor_to_world = worldMapping();
        // The ROI's slice of the column table: the recording rebuilds this map exactly.
        rec.sensor_to_world.z_column_offset_mm = mapping.z_offset_mm;
        rec.camera = identity;
        rec.scan.roi_offset = p.roi_offset;
        rec.scan.profiles_per_block = p.profiles_per_block;
        rec.scan.profile_rate_hz = p.profile_rate_hz;
        rec.scan.exposure_us = p.exposure_us;
        rec.scan.y_spacing_mm = meanYSpacing(rec.row_info);
        rec.scan.trigger = p.trigger;
        rec.pickcell_version = kVersion;
        rec.created = nowUtc();
        map.row_info = rec.row_info;
        map.grid.x_origin_mm = rec.sensor_to_world.x.offset;
        map.grid.x_spacing_mm = rec.sensor_to_world.x.scale;
        map.grid.y_origin_mm = rec.row_info.empty() ? 0.0 : rec.row_info.front().y_mm;
        map.grid.y_spacing_mm = rec.scan.y_spacing_mm;
    }

    ScanResult grab() {
        ScanResult r;
        if (!camera || !stream) {
            r.status = Status::kNotOpen;
            r.message = "camera is not open: " + status.message;
            return r;
        }
        for (int i = 0; i < p.scan_attempts; ++i) {
            ++r.stats.attempts;
            ScanResult next = attempt(r);
            next.stats.attempts = r.stats.attempts;
            r = std::move(next);
            if (r.status != Status::kIncomplete) break;
            recycle(r);
            discard(r.recording);  // never hand on a partial map
            r.map = RangeMap{};
        }
        return r;
    }
};

ProfileCamera::ProfileCamera(AcquisitionParams params) : impl_(std::make_unique<Impl>()) {
    impl_->p = std::move(params);
}
ProfileCamera::~ProfileCamera() { close(); }

CameraStatus ProfileCamera::open() { return impl_->open(); }
ScanResult ProfileCamera::grabScan() { return impl_->grab(); }
void ProfileCamera::close() {
    impl_->release(impl_->status.code == Code::kCameraLost);
    if (impl_->status.ok()) impl_->status = fail(Code::kNotOpened, "camera was closed");
}
bool ProfileCamera::isOpen() const { return impl_->camera != nullptr; }
const CameraStatus& ProfileCamera::status() const { return impl_->status; }
const CameraIdentity& ProfileCamera::identity() const { return impl_->identity; }
const Scan3dInfo& ProfileCamera::scan3d() const { return impl_->scan3d; }
const AcquisitionParams& ProfileCamera::params() const { return impl_->p; }

}  // namespace pickcell
