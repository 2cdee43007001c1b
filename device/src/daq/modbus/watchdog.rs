//! The T7's own hardware watchdog, configured at connect: on a silence of the IO map's whole
//! seconds, DACs to centre and the enable line off (covers `kill -9` and a dead host).

use super::*;

impl ModbusDaq {
    /// The hardware watchdog's settings this map needs, as (register, value words): on a timeout
    /// of `daq.watchdog_timeout` s, every DAC in use to its centre, the enable line to off (its
    /// direction output), every other line left alone; no device reset, no strict mode.
    pub fn watchdog_settings(&self) -> Vec<(u16, [u16; 2])> {
        let enable = self.map.enable;
        let timeout = self.map.daq.watchdog_timeout;
        let mut settings = vec![
            (t7::WATCHDOG_ADVANCED_DEFAULT, t7::u32_words(0)),
            (t7::WATCHDOG_TIMEOUT_S_DEFAULT, t7::u32_words(timeout)),
            (t7::WATCHDOG_STARTUP_DELAY_S_DEFAULT, t7::u32_words(timeout)),
            (t7::WATCHDOG_STRICT_ENABLE_DEFAULT, t7::u32_words(0)),
            (t7::WATCHDOG_RESET_ENABLE_DEFAULT, t7::u32_words(0)),
            (t7::WATCHDOG_DIO_ENABLE_DEFAULT, t7::u32_words(1)),
            (
                t7::WATCHDOG_DIO_STATE_DEFAULT,
                t7::u32_words(enable.set(0, false)),
            ),
            (
                t7::WATCHDOG_DIO_DIRECTION_DEFAULT,
                t7::u32_words(1 << enable.dio),
            ),
            (
                t7::WATCHDOG_DIO_INHIBIT_DEFAULT,
                t7::u32_words(t7::DIO_ALL & !(1 << enable.dio)),
            ),
        ];
        for dac in 0..t7::DAC_COUNT {
            let centre = self
                .map
                .axis
                .iter()
                .find(|a| a.amplifier.dac == dac)
                .map(|a| a.amplifier.centre_volts);
            settings.push((
                t7::watchdog_dac_enable(dac),
                t7::u32_words(u32::from(centre.is_some())),
            ));
            settings.push((
                t7::watchdog_dac(dac),
                t7::f32_words(centre.unwrap_or(0.0) as f32),
            ));
        }
        settings
    }

    /// Configures the T7's watchdog ([`Self::watchdog_settings`]), enabled last. Its registers
    /// live in flash: each is read first and written only when it differs, and the watchdog is
    /// disabled while any other is written (the datasheet's rule).
    pub(super) fn configure_watchdog(&mut self) -> Result<(), DriverError> {
        let wanted = self.watchdog_settings();
        let mut differ = Vec::new();
        for (addr, words) in &wanted {
            let now = self.read_words(*addr, 2)?;
            if now.as_slice() != words.as_slice() {
                differ.push((*addr, *words));
            }
        }
        let enabled = self.read_u32(t7::WATCHDOG_ENABLE_DEFAULT)? == 1;
        if differ.is_empty() && enabled {
            return Ok(());
        }
        self.write_words(t7::WATCHDOG_ENABLE_DEFAULT, &t7::u32_words(0))?;
        for (addr, words) in &differ {
            self.write_words(*addr, words)?;
        }
        self.write_words(t7::WATCHDOG_ENABLE_DEFAULT, &t7::u32_words(1))?;
        tracing::info!(
            addr = %self.addr,
            timeout_s = self.map.daq.watchdog_timeout,
            registers_written = differ.len() + 2,
            "T7 hardware watchdog configured: on timeout DACs to centre, enable line off"
        );
        Ok(())
    }
}
