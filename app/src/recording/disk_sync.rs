//! The recording pushed onto the disk once a second by a thread of its own (`recorder sync`), so
//! the writer never stops draining the haptic thread's queue while the disk is slow: an `fsync`
//! on a machine busy writing other files can take seconds, and a writer waiting on it lets the
//! queue overflow. A request while the last sync still runs is dropped (the running one covers
//! most of it; the next second's asks again).

use std::fs::File;
use std::io;
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;

/// The syncing thread and the file it syncs.
#[derive(Debug)]
pub(super) struct DiskSync {
    file: File,
    requests: Option<SyncSender<()>>,
    thread: Option<JoinHandle<io::Result<()>>>,
}

impl DiskSync {
    /// Starts the thread on a handle of `file`.
    pub(super) fn start(file: File) -> io::Result<Self> {
        let handle = file.try_clone()?;
        let (requests, asked) = sync_channel(1);
        #[allow(clippy::disallowed_methods)] // The recorder's disk-sync thread.
        let thread = std::thread::Builder::new()
            .name("recorder sync".into())
            .spawn(move || sync_when_asked(&handle, &asked))?;
        Ok(Self {
            file,
            requests: Some(requests),
            thread: Some(thread),
        })
    }

    /// Asks for the data written so far to go onto the disk; never waits. Returns the error of a
    /// sync that failed (the thread stops at its first).
    pub(super) fn request(&mut self) -> io::Result<()> {
        match self.requests.as_ref().map(|r| r.try_send(())) {
            None | Some(Ok(())) | Some(Err(TrySendError::Full(()))) => Ok(()),
            Some(Err(TrySendError::Disconnected(()))) => self.stop_thread(),
        }
    }

    fn stop_thread(&mut self) -> io::Result<()> {
        self.requests = None;
        match self.thread.take().map(JoinHandle::join) {
            None => Ok(()),
            Some(Ok(result)) => result,
            Some(Err(_)) => Err(io::Error::other("the recorder's disk-sync thread panicked")),
        }
    }

    /// Waits for the thread, then puts the whole file (data and metadata) onto the disk.
    pub(super) fn finish(mut self) -> io::Result<()> {
        self.stop_thread()?;
        self.file.sync_all()
    }
}

fn sync_when_asked(file: &File, asked: &Receiver<()>) -> io::Result<()> {
    while asked.recv().is_ok() {
        file.sync_data()?;
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn requests_never_wait_and_the_last_sync_covers_the_file() {
        let path = std::env::temp_dir().join(format!("rehab-disk-sync-{}", std::process::id()));
        let file = File::create(&path).unwrap();
        let mut sync = DiskSync::start(file.try_clone().unwrap()).unwrap();
        use std::io::Write;
        let mut w = &file;
        for _ in 0..100 {
            w.write_all(&[7; 1024]).unwrap();
            sync.request().unwrap();
        }
        sync.finish().unwrap();
        assert_eq!(std::fs::metadata(&path).unwrap().len(), 100 * 1024);
        let _ = std::fs::remove_file(&path);
    }
}
