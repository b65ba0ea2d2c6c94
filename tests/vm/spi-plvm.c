// SPDX-License-Identifier: GPL-2.0
/*
 * spi-plvm: an SPI controller for the patchline VM test, with no wire behind it.
 *
 * QEMU's x86 machine has no SPI controller, so spidev (built into Debian's
 * kernel) has nothing to bind to. This module registers a controller with one
 * device (spi0.0, modalias "plvm-panel"; the test binds spidev to it through
 * driver_override) and keeps every transfer it is given, with the level of the
 * panel's D/C GPIO line (module parameter dc_gpio, a global GPIO number, e.g.
 * gpio-mockup's line 0) read at that moment, as a panel would latch it:
 *
 *   /sys/kernel/debug/spi-plvm/stream   records: u8 dc (0, 1, 0xff unknown),
 *                                       u32 length (little-endian), the bytes;
 *                                       any write empties it
 *
 * So `plrender --port spi:...,dev=/dev/spidev0.0` goes through the real spidev
 * driver and SPI core, and the test feeds the stream to its controller model.
 * Built out of tree at test time (tests/vm/prepare.sh).
 */
#include <linux/module.h>
#include <linux/platform_device.h>
#include <linux/spi/spi.h>
#include <linux/gpio.h>
#include <linux/gpio/consumer.h>
#include <linux/debugfs.h>
#include <linux/vmalloc.h>
#include <linux/mutex.h>
#include <linux/uaccess.h>
#include <asm/unaligned.h>

static int dc_gpio = -1;
module_param(dc_gpio, int, 0444);
MODULE_PARM_DESC(dc_gpio, "global GPIO number of the D/C line (-1: not sampled)");

#define STREAM_MAX (4u << 20)

static u8 *stream;
static size_t stream_len;
static unsigned long overflows;
static DEFINE_MUTEX(stream_lock);
static struct platform_device *pdev;
static struct spi_controller *ctlr;
static struct dentry *dir;

static int plvm_transfer_one(struct spi_controller *c, struct spi_device *spi,
			     struct spi_transfer *t)
{
	int dc = -1;

	if (dc_gpio >= 0) {
		struct gpio_desc *d = gpio_to_desc(dc_gpio);

		if (d)
			dc = gpiod_get_raw_value_cansleep(d);
	}
	mutex_lock(&stream_lock);
	if (t->tx_buf && stream_len + 5 + t->len <= STREAM_MAX) {
		stream[stream_len] = dc < 0 ? 0xff : (u8)dc;
		put_unaligned_le32(t->len, stream + stream_len + 1);
		memcpy(stream + stream_len + 5, t->tx_buf, t->len);
		stream_len += 5 + t->len;
	} else if (t->tx_buf) {
		overflows++;
	}
	mutex_unlock(&stream_lock);
	if (t->rx_buf)
		memset(t->rx_buf, 0, t->len);
	return 0;
}

static ssize_t stream_read(struct file *f, char __user *buf, size_t n, loff_t *pos)
{
	ssize_t r;

	mutex_lock(&stream_lock);
	r = simple_read_from_buffer(buf, n, pos, stream, stream_len);
	mutex_unlock(&stream_lock);
	return r;
}

static ssize_t stream_write(struct file *f, const char __user *buf, size_t n, loff_t *pos)
{
	mutex_lock(&stream_lock);
	stream_len = 0;
	overflows = 0;
	mutex_unlock(&stream_lock);
	return n;
}

static const struct file_operations stream_fops = {
	.owner = THIS_MODULE,
	.read = stream_read,
	.write = stream_write,
	.llseek = default_llseek,
};

static int __init plvm_init(void)
{
	struct spi_board_info bi = {
		.modalias = "plvm-panel",
		.max_speed_hz = 100000000,
		.chip_select = 0,
		.mode = SPI_MODE_0,
	};
	int ret;

	stream = vzalloc(STREAM_MAX);
	if (!stream)
		return -ENOMEM;
	pdev = platform_device_register_simple("spi-plvm", -1, NULL, 0);
	if (IS_ERR(pdev)) {
		ret = PTR_ERR(pdev);
		goto err_stream;
	}
	ctlr = spi_alloc_master(&pdev->dev, 0);
	if (!ctlr) {
		ret = -ENOMEM;
		goto err_pdev;
	}
	ctlr->bus_num = 0;
	ctlr->num_chipselect = 1;
	ctlr->mode_bits = SPI_CPOL | SPI_CPHA;
	ctlr->bits_per_word_mask = SPI_BPW_MASK(8);
	ctlr->max_speed_hz = 100000000;
	ctlr->transfer_one = plvm_transfer_one;
	ret = spi_register_controller(ctlr);
	if (ret) {
		spi_controller_put(ctlr);
		goto err_pdev;
	}
	if (!spi_new_device(ctlr, &bi)) {
		ret = -ENODEV;
		goto err_ctlr;
	}
	dir = debugfs_create_dir("spi-plvm", NULL);
	debugfs_create_file("stream", 0600, dir, NULL, &stream_fops);
	debugfs_create_ulong("overflows", 0400, dir, &overflows);
	return 0;

err_ctlr:
	spi_unregister_controller(ctlr);
err_pdev:
	platform_device_unregister(pdev);
err_stream:
	vfree(stream);
	return ret;
}

static void __exit plvm_exit(void)
{
	debugfs_remove_recursive(dir);
	spi_unregister_controller(ctlr);
	platform_device_unregister(pdev);
	vfree(stream);
}

module_init(plvm_init);
module_exit(plvm_exit);
MODULE_DESCRIPTION("SPI controller that records transfers, for the patchline VM test");
MODULE_LICENSE("GPL");
