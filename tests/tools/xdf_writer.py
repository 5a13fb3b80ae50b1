"""The chunks of an XDF file, written from the format's specification
(https://github.com/sccn/xdf/wiki/Specifications): for the test scripts that write XDF
files, independently of the reader under test."""
import struct


def varlen(n):
    """A chunk's length: 1, 4 or 8 bytes, after a byte saying which."""
    if n < 256:
        return bytes([1]) + struct.pack("<B", n)
    if n < 2 ** 32:
        return bytes([4]) + struct.pack("<I", n)
    return bytes([8]) + struct.pack("<Q", n)


def chunk(tag, content):
    body = struct.pack("<H", tag) + content
    return varlen(len(body)) + body


def header(stream_id, xml):
    """A StreamHeader chunk (tag 2)."""
    return chunk(2, struct.pack("<I", stream_id) + xml.encode())


def file_start(markers_id=1):
    """The magic number, the FileHeader chunk and the header of a string "Markers" stream."""
    return (b"XDF:" + chunk(1, b'<?xml version="1.0"?><info><version>1.0</version></info>') +
            header(markers_id, '<?xml version="1.0"?><info><name>Markers</name><type>Markers</type>'
                               '<channel_count>1</channel_count><nominal_srate>0</nominal_srate>'
                               '<channel_format>string</channel_format></info>'))
