//! A ZIP archive of files made in memory, stored as they are (not compressed): what the
//! browser's viewer downloads for an export of several files (the roses' SVG and PNG, the
//! plots, the VTK files), so that the visitor gets one download, not one prompt a file.
//!
//! The format is PKWARE's APPNOTE (version 2.0 features only: no compression, no ZIP64): a
//! local header before each file's bytes, then the central directory and its end record.

/// When the files of an archive were made, as a ZIP entry records it: local time, to two
/// seconds, from 1980 (the format's first year; earlier dates are written as its start).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Modified {
    /// The year, e.g. 2026.
    pub year: u16,
    /// The month, 1–12.
    pub month: u8,
    /// The day of the month, 1–31.
    pub day: u8,
    /// The hour, 0–23.
    pub hour: u8,
    /// The minute, 0–59.
    pub minute: u8,
    /// The second, 0–59 (rounded down to an even one).
    pub second: u8,
}

impl Modified {
    /// The MS-DOS time and date fields of this moment.
    fn dos(self) -> (u16, u16) {
        if self.year < 1980 {
            return (0, 1 << 5 | 1);
        }
        let time =
            u16::from(self.hour) << 11 | u16::from(self.minute) << 5 | u16::from(self.second / 2);
        let date =
            (self.year - 1980).min(127) << 9 | u16::from(self.month) << 5 | u16::from(self.day);
        (time, date)
    }
}

/// The version of the format needed to read the archive (2.0) and that wrote it (MS-DOS
/// attributes, 2.0: the reader gives the files its usual permissions).
const VERSION: u16 = 20;
/// General purpose flag: the file names are UTF-8.
const UTF8_NAMES: u16 = 1 << 11;
/// The most files an archive without ZIP64 records holds.
const MAX_FILES: usize = u16::MAX as usize;

/// A ZIP archive of `files` (each a name and its bytes, in this order), each stored as it
/// is and dated `modified`; an error, naming the file, when the archive would need ZIP64
/// (more than 65,535 files, or 4 GiB or more in all).
pub fn stored_zip<'a>(
    files: impl IntoIterator<Item = (&'a str, &'a [u8])>,
    modified: Modified,
) -> Result<Vec<u8>, String> {
    let (time, date) = modified.dos();
    let mut archive = Vec::new();
    let mut directory = Vec::new();
    let mut count = 0usize;
    for (name, bytes) in files {
        count += 1;
        if count > MAX_FILES {
            return Err(format!(
                "{name}: an archive holds at most {MAX_FILES} files"
            ));
        }
        let too_large = || format!("{name}: the archive would reach 4 GiB");
        let offset = u32::try_from(archive.len()).map_err(|_| too_large())?;
        let size = u32::try_from(bytes.len()).map_err(|_| too_large())?;
        let name_length = u16::try_from(name.len())
            .map_err(|_| format!("{name}: a file name is at most 65,535 bytes"))?;
        let crc = crc32fast::hash(bytes);
        // The fields a local header and a central directory entry share, from "version
        // needed" to the extra field's length.
        let mut common = Vec::with_capacity(26);
        for half in [VERSION, UTF8_NAMES, 0, time, date] {
            common.extend_from_slice(&half.to_le_bytes());
        }
        for word in [crc, size, size] {
            common.extend_from_slice(&word.to_le_bytes());
        }
        common.extend_from_slice(&name_length.to_le_bytes());
        common.extend_from_slice(&0u16.to_le_bytes());

        archive.extend_from_slice(&0x0403_4b50u32.to_le_bytes());
        archive.extend_from_slice(&common);
        archive.extend_from_slice(name.as_bytes());
        archive.extend_from_slice(bytes);

        directory.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        directory.extend_from_slice(&VERSION.to_le_bytes());
        directory.extend_from_slice(&common);
        // The comment's length, the disk, the internal and the external attributes.
        for half in [0u16, 0, 0, 0, 0] {
            directory.extend_from_slice(&half.to_le_bytes());
        }
        directory.extend_from_slice(&offset.to_le_bytes());
        directory.extend_from_slice(name.as_bytes());
    }
    let too_large = || "the archive would reach 4 GiB".to_owned();
    let directory_offset = u32::try_from(archive.len()).map_err(|_| too_large())?;
    let directory_size = u32::try_from(directory.len()).map_err(|_| too_large())?;
    archive.extend_from_slice(&directory);
    let entries = u16::try_from(count).expect("at most MAX_FILES files, checked above");
    archive.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    for half in [0u16, 0, entries, entries] {
        archive.extend_from_slice(&half.to_le_bytes());
    }
    archive.extend_from_slice(&directory_size.to_le_bytes());
    archive.extend_from_slice(&directory_offset.to_le_bytes());
    archive.extend_from_slice(&0u16.to_le_bytes());
    Ok(archive)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{Cursor, Read};

    const MADE: Modified = Modified {
        year: 2026,
        month: 12,
        day: 21,
        hour: 22,
        minute: 17,
        second: 43,
    };

    /// Each file of `archive` as an independent reader (the `zip` crate) reads it: its name,
    /// its bytes (the reader checks them against the CRC-32 recorded) and its date.
    fn read_back(archive: Vec<u8>) -> Vec<(String, Vec<u8>, zip::DateTime)> {
        let mut reader = zip::ZipArchive::new(Cursor::new(archive)).expect("a ZIP archive");
        (0..reader.len())
            .map(|k| {
                let mut file = reader.by_index(k).unwrap();
                let mut bytes = Vec::new();
                file.read_to_end(&mut bytes)
                    .expect("bytes matching their CRC");
                let date = file.last_modified().expect("a date");
                (file.name().expect("a UTF-8 name").into_owned(), bytes, date)
            })
            .collect()
    }

    #[test]
    fn a_zip_reader_reads_back_each_file_in_order_with_its_date() {
        let png = [0x89, b'P', b'N', b'G', 0, 0xff, 13, 10];
        let files: [(&str, &[u8]); 3] = [
            ("roses-400.svg", b"<svg>petals</svg>"),
            ("roses-400.png", &png),
            ("empty-\u{3c6}.txt", b""),
        ];
        let archive = stored_zip(files, MADE).unwrap();
        let read = read_back(archive);
        assert_eq!(read.len(), 3);
        for ((name, bytes, date), (expected_name, expected_bytes)) in read.iter().zip(files) {
            assert_eq!(
                (name.as_str(), bytes.as_slice()),
                (expected_name, expected_bytes)
            );
            // To two seconds: 43 s is written as 42.
            assert_eq!(
                (date.year(), date.month(), date.day()),
                (2026, 12, 21),
                "{name}"
            );
            assert_eq!((date.hour(), date.minute(), date.second()), (22, 17, 42));
        }
    }

    #[test]
    fn an_empty_archive_is_a_valid_one() {
        assert!(read_back(stored_zip([], MADE).unwrap()).is_empty());
    }

    #[test]
    fn dates_before_the_format_begins_are_its_first_day() {
        let early = Modified { year: 1970, ..MADE };
        let read = read_back(stored_zip([("a", &b"x"[..])], early).unwrap());
        let date = read[0].2;
        assert_eq!((date.year(), date.month(), date.day()), (1980, 1, 1));
    }

    #[test]
    fn more_files_than_the_format_holds_are_refused_naming_the_first_left_out() {
        let names: Vec<String> = (0..=MAX_FILES).map(|k| format!("f{k}")).collect();
        let files = names.iter().map(|name| (name.as_str(), &b""[..]));
        let error = stored_zip(files, MADE).unwrap_err();
        assert_eq!(error, "f65535: an archive holds at most 65535 files");
        // As many as it holds are written.
        let files = names[..MAX_FILES].iter().map(|n| (n.as_str(), &b""[..]));
        assert_eq!(read_back(stored_zip(files, MADE).unwrap()).len(), MAX_FILES);
    }
}
