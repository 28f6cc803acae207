/**
 * @file sensors.h
 * @brief One sensor sample, in the firmware's formats (formats.h), as the controller and supervisor take it.
 */
#ifndef MRS_SENSORS_H
#define MRS_SENSORS_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** One sensor sample, as the sensor frame delivers it. */
typedef struct {
    int32_t x_rel;       /**< deflection zs - z0, Q7.24 m */
    int32_t v_rel;       /**< relative velocity, Q11.20 m/s */
    int32_t a_seat;      /**< seat acceleration, Q15.16 m/s^2 */
    int32_t a_floor;     /**< cab-floor acceleration, Q15.16 m/s^2 */
    int32_t force;       /**< measured damper force, Q15.16 N */
    uint16_t sample_age; /**< periods since this sample was taken (0: fresh) */
    uint16_t cmd_age;    /**< periods since the last valid enable command */
    bool enable;         /**< the vehicle enables semi-active control */
} mrs_sensors_t;

#ifdef __cplusplus
}
#endif

#endif /* MRS_SENSORS_H */
