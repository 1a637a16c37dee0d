#!/usr/bin/env python3
"""Converts an X window dump (xwd -root, 32 bits per pixel, TrueColor) to an RGB PNG."""
import struct, zlib, sys
data=open(sys.argv[1],'rb').read()
h=struct.unpack('>25I', data[:100])
header_size=h[0]; width=h[4]; height=h[5]; byte_order=h[7]; bpp=h[11]; bpl=h[12]; ncolors=h[19]
off=header_size+ncolors*12
rows=[]
for y in range(height):
    line=data[off+y*bpl: off+y*bpl+width*4]
    row=bytearray(b'\x00')
    for x in range(width):
        px=line[4*x:4*x+4]
        if byte_order==0: b,g,r,a=px
        else: a,r,g,b=px
        row+=bytes((r,g,b))
    rows.append(bytes(row))
raw=b''.join(rows)
def chunk(t,d): return struct.pack('>I',len(d))+t+d+struct.pack('>I',zlib.crc32(t+d)&0xffffffff)
png=b'\x89PNG\r\n\x1a\n'+chunk(b'IHDR',struct.pack('>IIBBBBB',width,height,8,2,0,0,0))+chunk(b'IDAT',zlib.compress(raw,9))+chunk(b'IEND',b'')
open(sys.argv[2],'wb').write(png)
print(width,height)
